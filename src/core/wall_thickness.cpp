#include "core/wall_thickness.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/random.h"
#include "core/raycast.h"
#include "core/sampling.h"

namespace anthesis::core {

double WallThickness::quantile(double q) const {
  if (empty()) return 0.0;
  const double at = std::clamp(q, 0.0, 1.0) * static_cast<double>(thickness.size() - 1);
  return thickness[static_cast<size_t>(std::lround(at))];
}

double WallThickness::fraction_below(double t) const {
  if (empty()) return 0.0;
  const auto it = std::lower_bound(thickness.begin(), thickness.end(), t);
  return static_cast<double>(it - thickness.begin()) / static_cast<double>(thickness.size());
}

WallThickness wall_thickness(const TriangleMesh& mesh, const WallThicknessOptions& opt) {
  if (mesh.empty()) throw InputError("wall thickness: the mesh has no triangles");
  if (opt.samples < 1) throw InputError("wall thickness: samples = " + std::to_string(opt.samples) + " must be at least 1");
  Random rng(opt.seed);
  const SurfaceSamples s = sample_surface(mesh, opt.samples, rng);
  const RayCaster caster({mesh});
  // The ray leaves its own triangle: a start a hair inside, and hits on the start's triangle skipped.
  const double hair = 1e-7 * mesh.bounds().diagonal();
  std::vector<double> t(s.points.size(), -1.0);
  tbb::parallel_for(size_t{0}, s.points.size(), [&](size_t i) {
    const Triangle& tri = mesh.triangles[static_cast<size_t>(s.triangles[i])];
    const Vec3 a = mesh.positions[tri[0]], b = mesh.positions[tri[1]], c = mesh.positions[tri[2]];
    Vec3 n = (b - a).cross(c - a);
    if (!(n.norm() > 0.0)) return;
    n.normalize();
    const Vec3 from = s.points[i] - hair * n;
    RayHit h = caster.intersect(from, -n);
    if (h.hit && h.triangle == s.triangles[i]) h = caster.intersect(from, -n, 1e30, h.t * (1.0 + 1e-9) + hair);
    // A wall's far side faces the other way (its outward normal within 60 degrees of the ray);
    // a face met at a slant is the other side of a concave crease, not of a wall, and a ray
    // that starts there measures nothing.
    if (h.hit && h.normal.dot(n) < -0.5) t[i] = h.t + hair;
  });
  WallThickness out;
  out.samples = static_cast<int>(s.points.size());
  for (const double x : t)
    if (x > 0.0) out.thickness.push_back(x);
  std::sort(out.thickness.begin(), out.thickness.end());
  return out;
}

}  // namespace anthesis::core
