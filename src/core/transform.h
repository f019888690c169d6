#pragma once
/// Rigid-plus-scale transform as glTF nodes store it: translation, rotation, scale (TRS).
#include "core/types.h"

namespace anthesis::core {

struct Transform {
  Vec3 translation = Vec3::Zero();    ///< metres
  Quat rotation = Quat::Identity();   ///< unit quaternion
  Vec3 scale = Vec3::Ones();          ///< per-axis scale

  /// The 4x4 matrix T * R * S.
  Mat4 matrix() const;
  Vec3 apply_point(const Vec3& p) const;
  /// Transforms a direction (no translation); for normals use normal_matrix().
  Vec3 apply_vector(const Vec3& v) const;
  /// Inverse-transpose of the linear part, for normals.
  Mat3 normal_matrix() const;
  /// Decomposes an affine matrix without shear into TRS; throws InputError on shear or NaN.
  static Transform from_matrix(const Mat4& m);
  static Transform translate(const Vec3& t);
  static Transform rotate(const Quat& q);
  bool is_finite() const;
};

/// The transform that applies `local` first, then `parent`.
Transform compose(const Transform& parent, const Transform& local);

/// Rotation that turns unit vector `from` onto unit vector `to` (shortest arc).
Quat rotation_between(const Vec3& from, const Vec3& to);

}  // namespace anthesis::core
