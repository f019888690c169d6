#include "core/sampling.h"

#include <algorithm>
#include <string>

#include "core/error.h"

namespace anthesis::core {

SurfaceSamples sample_surface(const TriangleMesh& mesh, int count, Random& rng) {
  if (mesh.empty()) throw InputError("sample_surface: the mesh has no triangles");
  if (count < 1) throw InputError("sample_surface: count = " + std::to_string(count) + " is below 1");
  std::vector<double> cdf(mesh.triangles.size());
  double acc = 0.0;
  for (int t = 0; t < mesh.triangle_count(); ++t) cdf[t] = acc += mesh.triangle_area(t);
  if (!(acc > 0.0)) throw InputError("sample_surface: the mesh has zero area");
  SurfaceSamples s;
  s.points.reserve(count);
  s.triangles.reserve(count);
  s.barycentrics.reserve(count);
  for (int i = 0; i < count; ++i) {
    const double r = rng.uniform() * acc;
    const int t = static_cast<int>(std::min<size_t>(std::upper_bound(cdf.begin(), cdf.end(), r) - cdf.begin(), cdf.size() - 1));
    // A point of the unit square folded into the triangle: uniform over its area.
    double u = rng.uniform(), v = rng.uniform();
    if (u + v > 1.0) {
      u = 1.0 - u;
      v = 1.0 - v;
    }
    const auto& f = mesh.triangles[t];
    const Vec3& a = mesh.positions[f[0]];
    s.points.push_back(a + u * (mesh.positions[f[1]] - a) + v * (mesh.positions[f[2]] - a));
    s.triangles.push_back(t);
    s.barycentrics.emplace_back(1.0 - u - v, u, v);
  }
  return s;
}

}  // namespace anthesis::core
