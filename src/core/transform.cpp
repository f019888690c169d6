#include "core/transform.h"

#include <cmath>

#include "core/error.h"

namespace anthesis::core {

Mat4 Transform::matrix() const {
  Mat4 m = Mat4::Identity();
  m.block<3, 3>(0, 0) = rotation.normalized().toRotationMatrix() * scale.asDiagonal();
  m.block<3, 1>(0, 3) = translation;
  return m;
}

Vec3 Transform::apply_point(const Vec3& p) const {
  return rotation.normalized() * scale.cwiseProduct(p) + translation;
}

Vec3 Transform::apply_vector(const Vec3& v) const { return rotation.normalized() * scale.cwiseProduct(v); }

Mat3 Transform::normal_matrix() const {
  return rotation.normalized().toRotationMatrix() * scale.cwiseInverse().asDiagonal();
}

bool Transform::is_finite() const {
  return translation.allFinite() && rotation.coeffs().allFinite() && scale.allFinite();
}

Transform Transform::translate(const Vec3& t) {
  Transform x;
  x.translation = t;
  return x;
}

Transform Transform::rotate(const Quat& q) {
  Transform x;
  x.rotation = q.normalized();
  return x;
}

Transform Transform::from_matrix(const Mat4& m) {
  if (!m.allFinite()) throw InputError("transform matrix has a non-finite entry");
  Transform t;
  t.translation = m.block<3, 1>(0, 3);
  Mat3 a = m.block<3, 3>(0, 0);
  Vec3 s(a.col(0).norm(), a.col(1).norm(), a.col(2).norm());
  if (s.minCoeff() <= 0.0) throw InputError("transform matrix is singular");
  Mat3 r = a * s.cwiseInverse().asDiagonal();
  if (r.determinant() < 0.0) {  // a mirror: put it into the scale
    s.x() = -s.x();
    r.col(0) = -r.col(0);
  }
  if ((r.transpose() * r - Mat3::Identity()).norm() > 1e-6)
    throw InputError("transform matrix has shear, which a TRS transform cannot hold");
  t.rotation = Quat(r).normalized();
  t.scale = s;
  return t;
}

Transform compose(const Transform& parent, const Transform& local) {
  return Transform::from_matrix(parent.matrix() * local.matrix());
}

Quat rotation_between(const Vec3& from, const Vec3& to) {
  return Quat::FromTwoVectors(from, to).normalized();
}

}  // namespace anthesis::core
