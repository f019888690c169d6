#pragma once
/// Closest points on triangle meshes: the one point-to-surface query of Anthesis (surface
/// distances in eval, struts in solid, correspondences of the scan registration in paper 003
/// Sec. 5.1). CGAL's AABB tree stays inside closest_point.cpp.
#include <limits>
#include <memory>
#include <vector>

#include "core/mesh.h"
#include "core/types.h"

namespace anthesis::core {

/// A point of a triangle with its barycentric weights (of corners a, b, c; sum 1).
struct TrianglePoint {
  Vec3 point = Vec3::Zero();
  Vec3 barycentric = Vec3(1, 0, 0);
};

/// The point of triangle abc nearest to p (Ericson, Real-Time Collision Detection 5.1.5); a
/// degenerate triangle (zero area) is taken as the nearest of its three edges.
TrianglePoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

/// The answer of a closest-point query.
struct ClosestPoint {
  Vec3 point = Vec3::Zero();  ///< metres
  int triangle = -1;          ///< index into the mesh's triangles
  double distance = std::numeric_limits<double>::infinity();  ///< |p - point|, metres
  Vec3 barycentric = Vec3(1, 0, 0);  ///< of `point` in `triangle`
};

/// Nearest points on one mesh, built once and asked many times. Every triangle counts,
/// degenerate ones as their edges, whether or not the mesh is closed or manifold. The search
/// compares the exact point-to-triangle points of closest_point_on_triangle, so a distance is
/// the brute-force minimum over all triangles (equal up to the last bit, but where two
/// triangles are equally near to within rounding). Queries are const and thread-safe.
class SurfaceQuery {
 public:
  /// Copies the triangles; `mesh` need not outlive the query. Throws InputError on a mesh
  /// without triangles, an index out of range or a corner that is not finite.
  explicit SurfaceQuery(const TriangleMesh& mesh);
  ~SurfaceQuery();
  SurfaceQuery(SurfaceQuery&&) noexcept;
  SurfaceQuery& operator=(SurfaceQuery&&) noexcept;
  SurfaceQuery(const SurfaceQuery&) = delete;
  SurfaceQuery& operator=(const SurfaceQuery&) = delete;

  ClosestPoint closest(const Vec3& p) const;
  double distance(const Vec3& p) const { return closest(p).distance; }
  /// closest() of every point, in parallel; the same answers whatever the thread count.
  std::vector<ClosestPoint> closest_points(const std::vector<Vec3>& points) const;
  /// distance() of every point, in parallel; the same answers whatever the thread count.
  std::vector<double> distances(const std::vector<Vec3>& points) const;

  int triangle_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace anthesis::core
