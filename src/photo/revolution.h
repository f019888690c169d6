#pragma once
/// The underlying flower surface (paper 001, Sec. 4.2): a surface of revolution about the
/// flower's axis R through the centre o, whose generatrix is a polyline of (height along R,
/// radius) pairs. The cone of Sec. 4.1 is its first, one-segment case. Coordinates are the
/// camera's frame in pixels with o at the origin: x right, y up (the image's -y), z toward the
/// camera; under parallel projection a pixel (u, v) is the ray (u - o_x, o_y - v, t).
#include <optional>
#include <vector>

#include "core/types.h"
#include "photo/cone.h"

namespace anthesis::photo {

struct Revolution {
  Vec3 axis = Vec3::UnitZ();   ///< R, unit
  std::vector<Vec2> profile;   ///< (height along R, radius) from the apex outward, pixels
  /// The surface point nearest the camera on the ray through image offset `d` = (x - o_x,
  /// o_y - y); none when the ray misses.
  std::optional<Vec3> lift(const Vec2& d) const;
  /// A point of the surface from its height index parameter s in [0, profile size - 1] (linear
  /// between profile points) and its angle about R (from the frame's first axis).
  Vec3 point(double s, double angle) const;
  /// Unit vectors perpendicular to R that `point`'s angles are measured from (e1, e2 = R x e1).
  Vec3 e1() const;
  Vec3 e2() const;
  /// The generatrix's length from the apex, pixels.
  double length() const;
  /// The point at arc length s along the generatrix (clamped to it) and angle about R.
  Vec3 at(double s, double angle) const;
  /// (height along R, radius) at arc length s.
  Vec2 profile_at(double s) const;
  /// A surface point's chart coordinates: (arc length along the generatrix of the profile point
  /// nearest it, angle about R in (-pi, pi]).
  Vec2 chart(const Vec3& p) const;
};

/// The image of a camera-frame point (pixels, o at the origin) under the parallel projection.
inline Vec2 project_to_image(const Vec3& p, const Vec2& o) { return Vec2(o.x() + p.x(), o.y() - p.y()); }

/// The cone through the tips' circle, as a surface of revolution of `segments` equal segments
/// reaching `reach` times the tips' distance from o along the generatrix. A cone under
/// `min_height` as tall as it is wide (a flat flower, or a front view, where the height is
/// ill-conditioned) is taken flat: the plane through o across R. (Sec. 4.2's refinement keeps
/// the circles' heights, so it cannot bend a flat disc; a 2% cone in its place measured worse
/// on the simulated cosmos, 4.7% of the diameter from the true petals against 3.0%.)
Revolution cone_revolution(const Cone& cone, double reach = 1.4, int segments = 20, double min_height = 0.05);

}  // namespace anthesis::photo
