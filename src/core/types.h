#pragma once
/// Basic math types of Anthesis: double precision, metres, right-handed, +Y up.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace anthesis::core {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Quat = Eigen::Quaterniond;

constexpr double kPi = 3.14159265358979323846;

inline double deg_to_rad(double deg) { return deg * kPi / 180.0; }
inline double rad_to_deg(double rad) { return rad * 180.0 / kPi; }

/// Hermite step from 0 at e0 to 1 at e1, smooth in between; with e0 > e1 it falls instead.
inline double smoothstep(double e0, double e1, double x) {
  double t = (x - e0) / (e1 - e0);
  t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
  return t * t * (3 - 2 * t);
}

/// Floor and ceiling as int, inline: built for the baseline x86-64, std::floor is a call into
/// the maths library, which costs more than the rest of a texel's work. For |x| below 2^31.
inline int floor_int(double x) {
  const int i = static_cast<int>(x);
  return i > x ? i - 1 : i;
}
inline int ceil_int(double x) {
  const int i = static_cast<int>(x);
  return i < x ? i + 1 : i;
}

/// True when every component is finite (no NaN, no infinity).
template <typename Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& v) {
  return v.allFinite();
}

}  // namespace anthesis::core
