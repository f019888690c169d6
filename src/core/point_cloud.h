#pragma once
/// Point clouds: principal axes, normals from neighbourhoods, and a kd-tree for nearest,
/// k-nearest and radius queries (nanoflann, inside point_cloud.cpp only).
#include <memory>
#include <vector>

#include "core/types.h"

namespace anthesis::core {

/// Points with optional normals, as scanners give them (paper 003 Sec. 4.1).
struct PointCloud {
  std::vector<Vec3> positions;  ///< metres
  std::vector<Vec3> normals;    ///< unit vectors, one a position, or empty

  int size() const { return static_cast<int>(positions.size()); }
  bool empty() const { return positions.empty(); }
  bool has_normals() const { return !normals.empty(); }
};

/// Centroid and principal axes of a set of points.
struct PrincipalAxes {
  Vec3 centroid = Vec3::Zero();  ///< metres
  /// Columns: unit axes by descending variance, right-handed (column 2 = column 0 x column 1).
  Mat3 axes = Mat3::Identity();
  /// Variance along each axis (eigenvalues of the covariance, divided by the point count),
  /// m^2, descending.
  Vec3 eigenvalues = Vec3::Zero();
};

/// Throws InputError when `points` is empty.
PrincipalAxes principal_axes(const std::vector<Vec3>& points);

/// Which way each estimated normal points (a fitted plane has two).
enum class NormalOrientation {
  None,            ///< as the eigen-solver gives it
  TowardViewpoint, ///< toward `viewpoint`, as a scanner sees the surface
  /// Consistent between neighbours: propagated along a minimum spanning tree of the
  /// neighbour graph, weighted 1 - |n_i . n_j| (Hoppe et al. 1992); each connected part starts
  /// from its point farthest from its centroid, whose normal faces away from the centroid, so
  /// that a closed surface gets outward normals.
  Consistent,
};

struct NormalOptions {
  /// Points in each neighbourhood, the point itself included (>= 3); on a randomly sampled
  /// sphere 16 give normals within 5 degrees, 24 within 4.
  int neighbours = 16;
  NormalOrientation orientation = NormalOrientation::Consistent;
  Vec3 viewpoint = Vec3::Zero();  ///< metres, for TowardViewpoint
};

struct NormalEstimate {
  std::vector<Vec3> normals;  ///< unit, one a point
  /// Surface variation l_min / (l_0 + l_1 + l_2) of each neighbourhood (Pauly, Gross, Kobbelt
  /// 2002): 0 on a plane, 1/3 at most; large where the normal is unreliable.
  std::vector<double> variation;
  int components = 0;  ///< connected parts of the neighbour graph (Consistent only)
  int flipped = 0;     ///< normals the orientation turned over
};

/// Normals by PCA of the k nearest neighbours of each point. Deterministic, whatever the thread
/// count. Throws InputError on fewer points than neighbours or neighbours < 3.
NormalEstimate estimate_normals(const std::vector<Vec3>& points, const NormalOptions& opt = {});

/// One neighbour found by a query.
struct Neighbor {
  int index = -1;         ///< into the tree's points; -1 when there is none
  double distance = 0.0;  ///< metres
};

/// A kd-tree over 3D points. Queries are const and may run in parallel.
class KdTree {
 public:
  explicit KdTree(std::vector<Vec3> points);
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  /// The nearest point (index -1 and infinite distance when the tree is empty).
  Neighbor nearest(const Vec3& p) const;
  /// The min(k, size) nearest points, nearest first.
  std::vector<Neighbor> knn(const Vec3& p, int k) const;
  /// Every point closer than r (squared distance below r^2), nearest first.
  std::vector<Neighbor> radius(const Vec3& p, double r) const;

  const std::vector<Vec3>& points() const;
  int size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace anthesis::core
