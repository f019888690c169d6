#include "core/camera.h"

namespace anthesis::core {

Vec2 Camera::project(const Vec3& p) const {
  const double aspect = static_cast<double>(width) / height;
  double fx = 0, fy = 0;
  if (projection == Projection::Perspective) {
    const Vec3 q = p - eye;
    const double z = q.dot(forward);
    fx = q.dot(right) / (z * half_height * aspect);
    fy = q.dot(up) / (z * half_height);
  } else {
    const Vec3 q = p - eye;
    fx = q.dot(right) / (half_height * aspect);
    fy = q.dot(up) / half_height;
  }
  return Vec2((fx + 1.0) / 2.0 * width, (1.0 - fy) / 2.0 * height);
}

void Camera::ray(double x, double y, Vec3& origin, Vec3& direction) const {
  const double aspect = static_cast<double>(width) / height;
  const double fx = x / width * 2.0 - 1.0, fy = 1.0 - y / height * 2.0;
  if (projection == Projection::Perspective) {
    origin = eye;
    direction = (forward + right * fx * half_height * aspect + up * fy * half_height).normalized();
  } else {
    origin = eye + right * fx * half_height * aspect + up * fy * half_height;
    direction = forward;
  }
}

}  // namespace anthesis::core
