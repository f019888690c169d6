#pragma once
/// Distances between surfaces: Chamfer (mean) and Hausdorff (max), from area-weighted samples
/// and exact point-to-triangle distances (core's sampling and closest-point query).
#include <cstdint>
#include <string>
#include <vector>

#include "core/closest_point.h"
#include "core/mesh.h"
#include "core/options.h"
#include "core/random.h"
#include "core/sampling.h"

namespace anthesis::eval {

using core::Vec3;

/// Points drawn uniformly by area on a mesh's triangles (core::sample_surface).
using core::SurfaceSamples;
using core::sample_surface;

/// Exact distance from p to triangle abc (core::closest_point_on_triangle: Ericson, Real-Time
/// Collision Detection 5.1.5).
double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

/// Exact nearest-surface distance to one mesh: the brute-force minimum of
/// point_triangle_distance over its triangles, found by core's AABB-tree query.
using SurfaceDistance = core::SurfaceQuery;

/// Ranges are in distance_option_table().
struct DistanceOptions {
  int samples = 100000;  ///< points drawn on each mesh
  uint64_t seed = 1;     ///< sampling seed
};

/// The numbers of DistanceOptions with their ranges and help.
const core::OptionTable<DistanceOptions>& distance_option_table();

/// One direction: from samples of `from` to the surface of `to`.
struct OneSided {
  double mean = 0.0;
  double rms = 0.0;
  double max = 0.0;
};

struct DistanceReport {
  OneSided truth_to_other;  ///< completeness: how far the truth is from the other surface
  OneSided other_to_truth;  ///< accuracy: how far the other surface is from the truth
  double chamfer = 0.0;     ///< (mean truth->other + mean other->truth) / 2, metres
  double hausdorff = 0.0;   ///< max of both one-sided maxima, metres
  double truth_diagonal = 0.0;    ///< bounding-box diagonal of the truth
  double truth_max_extent = 0.0;  ///< longest bounding-box side of the truth
  /// Divided by the truth's bounding-box diagonal.
  double chamfer_by_diagonal() const { return chamfer / truth_diagonal; }
  double hausdorff_by_diagonal() const { return hausdorff / truth_diagonal; }
  /// Paper 003's convention: the truth scaled uniformly into a unit cube (longest side 1).
  double chamfer_unit_cube() const { return chamfer / truth_max_extent; }
  double hausdorff_unit_cube() const { return hausdorff / truth_max_extent; }
  int samples = 0;
  bool truth_points = false;  ///< the truth was a point cloud (its points, not surface samples)
  bool other_points = false;
};

/// Chamfer and Hausdorff distances between `truth` and `other`.
DistanceReport compare_meshes(const core::TriangleMesh& truth, const core::TriangleMesh& other,
                              const DistanceOptions& opt = {});

/// Like compare_meshes, where either may be a point cloud (a scan: positions, no triangles): a
/// cloud's samples are its points (every k-th beyond `samples`), and distances to it are to its
/// nearest point. Two surfaces give compare_meshes' figures exactly.
DistanceReport compare_geometry(const core::TriangleMesh& truth, const core::TriangleMesh& other, const DistanceOptions& opt = {});

struct AlignOptions {
  int iterations = 50;
  int samples = 20000;      ///< points of `other` matched each iteration
  double tolerance = 1e-7;  ///< stop when the RMS falls by less than this, over the truth's diagonal
  uint64_t seed = 1;
};

struct Alignment {
  core::Mat4 transform = core::Mat4::Identity();  ///< other -> truth's frame
  double rms = 0.0;                               ///< of the pairs matched last, before its step, metres
  int iterations = 0;
};

/// The rigid transform that brings `other` onto `truth` (ICP from where it is, point-to-plane
/// against a surface, point-to-point against a cloud: a rough initial overlap is assumed).
/// Either may be a point cloud.
Alignment align_rigid(const core::TriangleMesh& truth, const core::TriangleMesh& other, const AlignOptions& opt = {});
/// `m` with every position (and normal) moved by `t`.
core::TriangleMesh transformed(const core::TriangleMesh& m, const core::Mat4& t);

/// The report as a JSON object (metres and both normalisations).
std::string distance_report_json(const DistanceReport& r);

}  // namespace anthesis::eval
