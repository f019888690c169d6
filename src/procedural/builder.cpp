#include "procedural/builder.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace anthesis::procedural::detail {

using core::Quat;
using core::Vec2;
using core::Vec3;
using core::Vec4;

Quat about(const Vec3& axis, double rad) { return Quat(Eigen::AngleAxisd(rad, axis)); }

Quat ring_orientation(double azimuth, double open) {
  return about(Vec3::UnitY(), -azimuth) * about(Vec3::UnitZ(), 0.5 * core::kPi - open);
}

flower::Material material(const Vec3& c, double roughness, bool sheet, std::shared_ptr<const core::Image> tex) {
  flower::Material m;
  m.base_color = tex ? Vec4(1, 1, 1, 1) : Vec4(c.x(), c.y(), c.z(), 1.0);
  m.roughness = roughness;
  m.double_sided = sheet;
  m.texture = std::move(tex);
  return m;
}

VeinCurve open_vein(double length, double central_curve) {
  const double tip = -(central_curve - 0.5) * 2.0 * (0.5 * core::kPi);
  return VeinCurve::from_angles(length, [tip](double s) { return tip * std::pow(s, 1.6); });
}

double curl_from_weight(double omega, double half_width) { return core::deg_to_rad(3.0 * omega) / std::max(half_width, 1e-12); }

OutlineParams outline(const BuildInputs& in, const char* group, double size) {
  const ParamSet& P = in.P;
  const double u = in.u;
  const std::string g = group;
  OutlineParams o;
  o.length = P.num(g + ".length") * u * size;
  o.width = P.num(g + ".width") * u * size;
  o.control_points = P.integer(g + ".control_points");
  o.symmetric = P.flag(g + ".symmetry");
  o.widest_at = P.num(g + ".widest_at");
  o.base_width = P.num(g + ".base_width");
  o.tip_sharpness = P.num(g + ".tip_sharpness");
  if (g == "petal") o.jitter = P.num("petal.jitter");
  if (g == "leaf") {
    o.serrate = P.flag("leaf.serrate_mode");
    o.teeth = P.integer("leaf.sawt_num");
    o.tooth_height = P.num("leaf.saw_height");
    o.tooth_pattern = P.integer("leaf.saw_pattern");
  }
  return o;
}

std::vector<Vec2> bud_profile(double length, double base_r, double close, double bud_r, double bud_pos, double tip_frac) {
  const double R = std::max(bud_r, base_r + 1e-6);
  const double tip_r = tip_frac * R, converge = core::deg_to_rad(65.0 * (1.0 - tip_frac));
  auto hermite = [](const Vec2& p0, const Vec2& t0, const Vec2& p1, const Vec2& t1, double t) {
    const double t2 = t * t, t3 = t2 * t;
    return Vec2((2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + t) * t0 + (-2 * t3 + 3 * t2) * p1 + (t3 - t2) * t1);
  };
  const double ub = std::clamp(bud_pos, 0.05, 0.95);
  auto profile = [&](double k) {
    const Vec2 p0(base_r, 0.0), p1(R, ub * k), p2(tip_r, k);
    const double l1 = (p1 - p0).norm(), l2 = (p2 - p1).norm();
    const Vec2 t0 = l1 * Vec2(std::sin(close), std::cos(close)), t1a = l1 * Vec2(0, 1), t1b = l2 * Vec2(0, 1);
    const Vec2 t2 = l2 * Vec2(-std::sin(converge), std::cos(converge));
    std::vector<Vec2> pts;
    const int n = 48;
    for (int i = 0; i <= n; ++i) pts.push_back(hermite(p0, t0, p1, t1a, static_cast<double>(i) / n));
    for (int i = 1; i <= n; ++i) pts.push_back(hermite(p1, t1b, p2, t2, static_cast<double>(i) / n));
    return pts;
  };
  auto arc = [](const std::vector<Vec2>& pts) {
    double a = 0;
    for (size_t i = 1; i < pts.size(); ++i) a += (pts[i] - pts[i - 1]).norm();
    return a;
  };
  // The arc length grows with the height k: bisect for the petal's length.
  double lo = 0.0, hi = 2.0 * length;
  if (arc(profile(lo)) > length) return profile(lo);  // the petal is too short to reach the circle
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    (arc(profile(mid)) < length ? lo : hi) = mid;
  }
  return profile(0.5 * (lo + hi));
}

VeinCurve bud_vein(const std::vector<Vec2>& prof, double& chord_angle) {
  const Vec2 c = (prof.back() - prof.front()).normalized();
  chord_angle = std::atan2(c.x(), c.y());
  const Vec2 inward(-c.y(), c.x());
  std::vector<Vec3> pts;
  for (const Vec2& q : prof) pts.emplace_back((q - prof.front()).dot(c), (q - prof.front()).dot(inward), 0.0);
  return VeinCurve::from_polyline(pts);
}

double profile_radius(const std::vector<Vec2>& prof, double s) {
  double acc = 0.0;
  for (size_t i = 1; i < prof.size(); ++i) {
    const double l = (prof[i] - prof[i - 1]).norm();
    if (acc + l >= s) return prof[i - 1].x() + (prof[i].x() - prof[i - 1].x()) * ((s - acc) / std::max(l, 1e-300));
    acc += l;
  }
  return prof.back().x();
}

}  // namespace anthesis::procedural::detail
