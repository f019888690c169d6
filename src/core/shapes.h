#pragma once
/// Primitive shapes: surfaces of revolution, swept tubes, ellipsoids, spheres, boxes.
/// Every closed shape here is a closed, edge- and vertex-manifold mesh facing outward.
#include <functional>
#include <vector>

#include "core/mesh.h"
#include "core/polyline.h"

namespace anthesis::core {

struct RevolutionOptions {
  int segments = 32;  ///< samples around the axis, >= 3
};

/// Revolves a profile about the +Y axis. Profile points are (radius, height), radius >= 0; a
/// profile end with radius 0 becomes a single pole vertex, so a profile that starts and ends on
/// the axis gives a closed mesh. The profile is traversed from bottom to top for outward faces.
/// UV: u around (0..1), v along the profile (0 at the first point).
TriangleMesh surface_of_revolution(const std::vector<Vec2>& profile, const RevolutionOptions& opt = {});

struct SweepOptions {
  int segments = 12;           ///< samples around the tube, >= 3
  bool cap_start = true;       ///< close the first end (a pole when its radius is 0)
  bool cap_end = true;         ///< close the last end
  Vec3 first_normal = Vec3::UnitZ();  ///< initial frame normal (see rotation_minimizing_frames)
};

/// Sweeps a circle of radius radii[i] along the centreline points (rotation-minimising frames)
/// into a tube with flat caps. radii has one entry a point (or one entry for a constant
/// radius). Throws InputError on fewer than 2 points, a negative or non-finite radius.
/// UV: u around, v along the curve (0 at the start).
TriangleMesh sweep_tube(const Polyline& centreline, const std::vector<double>& radii, const SweepOptions& opt = {});

/// Axis-aligned ellipsoid with semi-axes `radii` (metres) around `center`, as a latitude-
/// longitude mesh with two poles; rings >= 2, segments >= 3.
TriangleMesh ellipsoid(const Vec3& radii, const Vec3& center = Vec3::Zero(), int rings = 16, int segments = 24);

/// Geodesic sphere: an icosahedron subdivided `subdivisions` times, projected onto the sphere.
TriangleMesh icosphere(double radius, int subdivisions = 3, const Vec3& center = Vec3::Zero());

/// Axis-aligned box between `lo` and `hi` with 8 shared vertices and 12 triangles.
TriangleMesh box(const Vec3& lo, const Vec3& hi);

}  // namespace anthesis::core
