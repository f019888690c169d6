#pragma once
/// 3D polylines: skeletons, shaft axes, central veins, strokes.
#include <vector>

#include "core/types.h"

namespace anthesis::core {

/// A moving frame along a curve: tangent, normal and binormal, orthonormal and right-handed.
struct Frame {
  Vec3 tangent = Vec3::UnitX();
  Vec3 normal = Vec3::UnitY();
  Vec3 binormal = Vec3::UnitZ();
};

struct Polyline {
  std::vector<Vec3> points;
  bool closed = false;  ///< the last point connects back to the first

  int size() const { return static_cast<int>(points.size()); }
  /// Total length, metres (including the closing segment when closed).
  double length() const;
  /// Cumulative arc length at each point (0 at the first).
  std::vector<double> arc_lengths() const;
  /// Point at arc length s in [0, length()], linear between points.
  Vec3 point_at(double s) const;
  /// `count` points evenly spaced by arc length (both ends kept when open; when closed, the
  /// first point is kept and the closing point is not repeated). Throws InputError on an empty
  /// or zero-length polyline, or count < 2.
  Polyline resampled(int count) const;
  /// Unit tangents by central differences (one-sided at open ends).
  std::vector<Vec3> tangents() const;
  /// Rotation-minimising frames by the double reflection method (Wang, Juttler, Zheng, Liu
  /// 2008). `first_normal` is projected to be perpendicular to the first tangent; when it is
  /// (nearly) parallel to it, a perpendicular is chosen.
  std::vector<Frame> rotation_minimizing_frames(const Vec3& first_normal = Vec3::UnitZ()) const;
};

/// The distance from p to an open polyline through `points` (to the point itself for one point;
/// infinity for none).
double distance_to_polyline(const Vec3& p, const std::vector<Vec3>& points);

/// A unit vector perpendicular to `v` (which need not be unit).
Vec3 any_perpendicular(const Vec3& v);

}  // namespace anthesis::core
