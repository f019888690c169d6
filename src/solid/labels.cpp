#include "solid/labels.h"

#include <tbb/parallel_for.h>

#include "core/closest_point.h"
#include "core/error.h"

namespace anthesis::solid {

std::vector<int> triangle_organs(const flower::Plant& plant, const core::TriangleMesh& solid_mm, double scale) {
  // Every organ's surface in millimetres at print scale, one mesh, with each triangle's organ.
  core::TriangleMesh all;
  std::vector<int> owner;
  const double k = 1000.0 * scale;
  for (int i = 0; i < static_cast<int>(plant.organs.size()); ++i) {
    if (plant.organs[static_cast<size_t>(i)].mesh.empty()) continue;
    core::TriangleMesh m = plant.world_mesh(i);
    for (core::Vec3& p : m.positions) p *= k;
    owner.insert(owner.end(), m.triangles.size(), i);
    all.append(m);
  }
  if (all.empty()) throw InputError("solid: the plant has no triangles to colour the solid by");
  const core::SurfaceQuery query(all);
  std::vector<int> out(solid_mm.triangles.size(), 0);
  tbb::parallel_for(size_t{0}, out.size(), [&](size_t t) {
    const core::Triangle& tri = solid_mm.triangles[t];
    const core::Vec3 c = (solid_mm.positions[tri[0]] + solid_mm.positions[tri[1]] + solid_mm.positions[tri[2]]) / 3.0;
    out[t] = owner[static_cast<size_t>(query.closest(c).triangle)];
  });
  return out;
}

}  // namespace anthesis::solid
