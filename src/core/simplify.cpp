#include "core/simplify.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace anthesis::core {

SimplifyResult simplify(const TriangleMesh& mesh, const SimplifyOptions& opt) {
  if (!(opt.ratio > 0.0 && opt.ratio <= 1.0)) throw InputError("simplify: ratio = " + std::to_string(opt.ratio) + " is outside (0, 1]");
  if (!(opt.max_error >= 0.0 && opt.max_error <= 1.0))
    throw InputError("simplify: max_error = " + std::to_string(opt.max_error) + " is outside [0, 1]");
  SimplifyResult r;
  const size_t target = static_cast<size_t>(std::max(1.0, std::floor(mesh.triangle_count() * opt.ratio))) * 3;
  if (mesh.empty() || target >= mesh.triangles.size() * 3) {
    r.mesh = mesh;
    for (int i = 0; i < mesh.vertex_count(); ++i) r.kept.push_back(i);
    return r;
  }
  std::vector<float> pos(mesh.positions.size() * 3);
  for (size_t i = 0; i < mesh.positions.size(); ++i)
    for (int k = 0; k < 3; ++k) pos[3 * i + k] = static_cast<float>(mesh.positions[i][k]);
  std::vector<unsigned> idx;
  idx.reserve(mesh.triangles.size() * 3);
  for (const Triangle& t : mesh.triangles)
    for (int v : t) idx.push_back(static_cast<unsigned>(v));
  std::vector<unsigned> out(idx.size());
  float err = 0.0f;
  const size_t n = meshopt_simplify(out.data(), idx.data(), idx.size(), pos.data(), mesh.positions.size(), 3 * sizeof(float), target,
                                    static_cast<float>(opt.max_error), opt.lock_border ? static_cast<unsigned>(meshopt_SimplifyLockBorder) : 0u, &err);
  r.mesh = mesh;
  r.mesh.triangles.clear();
  for (size_t i = 0; i + 2 < n; i += 3)
    r.mesh.triangles.push_back({static_cast<int>(out[i]), static_cast<int>(out[i + 1]), static_cast<int>(out[i + 2])});
  std::vector<bool> used(mesh.positions.size(), false);
  for (const Triangle& t : r.mesh.triangles)
    for (int v : t) used[v] = true;
  for (int i = 0; i < mesh.vertex_count(); ++i)
    if (used[i]) r.kept.push_back(i);
  r.mesh.remove_unused_vertices();  // keeps the used vertices in their order, as `kept` lists them
  r.error = err;
  return r;
}

}  // namespace anthesis::core
