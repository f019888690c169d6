#pragma once
#include <algorithm>
/// Cameras of renders and photos (+Y up, right-handed, pixels x right and y down).
#include "core/types.h"

namespace anthesis::core {

enum class Projection { Perspective, Orthographic };

/// A pinhole or parallel camera: where it is, and how it maps points to pixels and pixels to
/// rays. The renderer makes one, the simulated photo records it, the photo pipeline fits one.
struct Camera {
  Projection projection = Projection::Perspective;
  Vec3 eye = Vec3::Zero();
  Vec3 forward = -Vec3::UnitZ();  ///< unit, into the scene
  Vec3 right = Vec3::UnitX();     ///< unit, the image's +x
  Vec3 up = Vec3::UnitY();        ///< unit, the image's -y (rows run down)
  double half_height = 1.0;  ///< orthographic: half the frame's height (plant units); perspective: tan(fov / 2)
  double near = 0.0;         ///< the near plane: nothing nearer the eye than this, along forward, is seen
  int width = 0;
  int height = 0;
  /// Pixel coordinates (x right, y down; pixel (i, j) covers [i, i+1) x [j, j+1)) of a point.
  Vec2 project(const Vec3& p) const;
  /// The ray through pixel coordinates (x, y): origin and unit direction.
  void ray(double x, double y, Vec3& origin, Vec3& direction) const;
  /// Where a ray of this direction crosses the near plane, in units of its (unit) direction.
  double near_t(const Vec3& direction) const { return near > 0.0 ? near / std::max(direction.dot(forward), 1e-9) : 0.0; }
};

}  // namespace anthesis::core
