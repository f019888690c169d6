// Rays against a surface of revolution made of truncated cones (one a profile segment).
#include "photo/revolution.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace anthesis::photo {

Vec3 Revolution::e1() const {
  const Vec3 r = axis.normalized();
  const Vec3 ref = std::abs(r.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return (ref - ref.dot(r) * r).normalized();
}

Vec3 Revolution::e2() const { return axis.normalized().cross(e1()); }

Vec3 Revolution::point(double s, double angle) const {
  if (profile.empty()) return Vec3::Zero();
  Vec2 zr = profile[0];
  if (profile.size() > 1) {
    const double c = std::clamp(s, 0.0, static_cast<double>(profile.size() - 1));
    const size_t k = std::min(static_cast<size_t>(c), profile.size() - 2);
    const double f = c - static_cast<double>(k);
    zr = (1 - f) * profile[k] + f * profile[k + 1];
  }
  return zr.x() * axis.normalized() + zr.y() * (std::cos(angle) * e1() + std::sin(angle) * e2());
}

double Revolution::length() const {
  double l = 0;
  for (size_t k = 1; k < profile.size(); ++k) l += (profile[k] - profile[k - 1]).norm();
  return l;
}

Vec2 Revolution::profile_at(double s) const {
  if (profile.empty()) return Vec2::Zero();
  double left = std::max(0.0, s);
  for (size_t k = 1; k < profile.size(); ++k) {
    const double l = (profile[k] - profile[k - 1]).norm();
    if (left <= l) return l > 0 ? Vec2(profile[k - 1] + (profile[k] - profile[k - 1]) * (left / l)) : profile[k];
    left -= l;
  }
  return profile.back();
}

Vec3 Revolution::at(double s, double angle) const {
  const Vec2 zr = profile_at(s);
  return zr.x() * axis.normalized() + zr.y() * (std::cos(angle) * e1() + std::sin(angle) * e2());
}

Vec2 Revolution::chart(const Vec3& p) const {
  const Vec3 r = axis.normalized();
  const double h = p.dot(r);
  const Vec3 radial = p - h * r;
  const Vec2 q(h, radial.norm());
  double best = std::numeric_limits<double>::infinity(), s_best = 0, run = 0;
  for (size_t k = 1; k < profile.size(); ++k) {
    const Vec2 a = profile[k - 1], d = profile[k] - profile[k - 1];
    const double l2 = d.squaredNorm();
    const double t = l2 > 0 ? std::clamp((q - a).dot(d) / l2, 0.0, 1.0) : 0.0;
    const double dist = (a + t * d - q).squaredNorm();
    if (dist < best) best = dist, s_best = run + t * std::sqrt(l2);
    run += std::sqrt(l2);
  }
  return Vec2(s_best, std::atan2(radial.dot(e2()), radial.dot(e1())));
}

std::optional<Vec3> Revolution::lift(const Vec2& d) const {
  const Vec3 r = axis.normalized();
  const Vec3 a(d.x(), d.y(), 0.0);
  const double h0 = a.dot(r), rz = r.z(), a2 = a.squaredNorm();
  double best = -std::numeric_limits<double>::infinity();
  bool found = false;
  auto take = [&](double t) {
    if (std::isfinite(t) && t > best) best = t, found = true;
  };
  for (size_t k = 0; k + 1 < profile.size(); ++k) {
    const double z0 = profile[k].x(), r0 = profile[k].y(), z1 = profile[k + 1].x(), r1 = profile[k + 1].y();
    const double zlo = std::min(z0, z1), zhi = std::max(z0, z1);
    if (zhi - zlo < 1e-9 * (1.0 + std::abs(r1 - r0))) {
      // A flat annulus: the plane P.R = z0.
      if (std::abs(rz) < 1e-12) continue;
      const double t = (z0 - h0) / rz;
      const double rad2 = a2 + t * t - z0 * z0;
      const double rlo = std::min(r0, r1), rhi = std::max(r0, r1);
      if (rad2 >= rlo * rlo - 1e-9 && rad2 <= rhi * rhi + 1e-9) take(t);
      continue;
    }
    // |P|^2 - h^2 = (r0 + (h - z0) m)^2 with h = h0 + t rz.
    const double m = (r1 - r0) / (z1 - z0);
    const double c0 = r0 + (h0 - z0) * m;
    const double qa = 1.0 - rz * rz - m * m * rz * rz;
    const double qb = -2.0 * h0 * rz - 2.0 * c0 * m * rz;
    const double qc = a2 - h0 * h0 - c0 * c0;
    auto check = [&](double t) {
      const double h = h0 + t * rz;
      if (h < zlo - 1e-9 || h > zhi + 1e-9) return;
      if (r0 + (h - z0) * m < -1e-9) return;
      take(t);
    };
    if (std::abs(qa) < 1e-12) {
      if (std::abs(qb) > 1e-12) check(-qc / qb);
      continue;
    }
    const double disc = qb * qb - 4 * qa * qc;
    if (disc < 0) continue;
    const double sq = std::sqrt(disc);
    check((-qb + sq) / (2 * qa));
    check((-qb - sq) / (2 * qa));
  }
  if (!found) return std::nullopt;
  return Vec3(d.x(), d.y(), best);
}

Revolution cone_revolution(const Cone& cone, double reach, int segments, double min_height) {
  if (!(reach > 0) || segments < 1 || !(min_height >= 0)) throw InputError("cone_revolution: reach and segments must be positive");
  Revolution s;
  s.axis = cone.axis.normalized();
  const double rho = cone.major;
  const double h = cone.height < min_height * rho ? 0.0 : cone.height;
  for (int k = 0; k <= segments; ++k) {
    const double f = reach * k / segments;
    s.profile.emplace_back(f * h, f * rho);
  }
  return s;
}

}  // namespace anthesis::photo
