#include "procedural/shaft.h"

#include <cmath>
#include <string>

#include "core/check.h"
#include "core/shapes.h"
#include "core/transform.h"

namespace anthesis::procedural {

using core::Vec3;

Tube build_tube(const TubeParams& p, core::Random& rng, const char* what) {
  auto range = [&](const char* name, double v, double lo, double hi) { core::require_range(std::string(what) + "." + name, v, lo, hi); };
  range("length", p.length, 1e-5, 100.0);
  range("base_radius", p.base_radius, 1e-6, 1.0);
  range("tip_radius", p.tip_radius, 1e-6, 1.0);
  range("bend", p.bend, -3.0, 3.0);
  range("rings", p.rings, 2, 1000);
  range("segments", p.segments, 3, 256);
  range("fluctuation", p.fluctuation, 0.0, 0.5);
  Tube t;
  const int n = p.rings;
  std::vector<double> radii;
  Vec3 pos = Vec3::Zero();
  for (int i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / (n - 1);
    if (i > 0) {
      const double th = p.bend * (s - 0.5 / (n - 1));  // angle at the segment's middle
      pos += (p.length / (n - 1)) * Vec3(std::sin(th), std::cos(th), 0.0);
    }
    t.axis.points.push_back(pos);
    radii.push_back((p.base_radius + s * (p.tip_radius - p.base_radius)) * (1.0 + rng.jitter(p.fluctuation)));
  }
  core::SweepOptions so;
  so.segments = p.segments;
  t.mesh = core::sweep_tube(t.axis, radii, so);
  t.tip = t.axis.points.back();
  t.tip_direction = Vec3(std::sin(p.bend), std::cos(p.bend), 0.0);
  return t;
}

core::TriangleMesh oriented_ellipsoid(const Vec3& diameters, const Vec3& center, const Vec3& axis, double fluctuation,
                                      core::Random& rng, int rings, int segments) {
  core::TriangleMesh m = core::ellipsoid(0.5 * diameters, Vec3::Zero(), rings, segments);
  for (Vec3& v : m.positions) v *= 1.0 + rng.jitter(fluctuation);
  const core::Quat q = core::rotation_between(Vec3::UnitY(), axis.normalized());
  core::Transform tr;
  tr.rotation = q;
  tr.translation = center;
  m.transform(tr.matrix());
  m.compute_normals();
  return m;
}

}  // namespace anthesis::procedural
