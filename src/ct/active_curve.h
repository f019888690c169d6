#pragma once
/// Active curves of paper 000 (Section 5.1): an initial polyline by Dijkstra's shortest paths
/// between successive control points on the 26-neighbour graph of V_f with the edge cost of
/// Eq. 11, joined and resampled at interval h, then gradient descent on Eq. 10 (the bi-Laplacian
/// smoothness with fixed ends and zero end Laplacians, plus the metric length, whose gradient is
/// taken by central differences on the voxel grid). Points are in voxel index space.
#include <array>
#include <functional>
#include <vector>

#include "ct/metric.h"

namespace anthesis::ct {

struct CurveOptions {
  double h = 6.0;             ///< voxels, the resampling interval (paper: 6 voxel pitches)
  double alpha = -1.0;        ///< weight of the metric term; < 0: 0.01 / h^2 (paper)
  double epsilon = -1.0;      ///< descent step; < 0: 0.005 h^4 (paper)
  int max_iterations = 300;   ///< (paper: converged within 300)
  double tolerance = 1e-3;    ///< voxels: stop when the mean vertex change falls below (paper: 10^-3 voxel pitches)
  /// Dijkstra's edge cost: false, Eq. 11 as printed (the quadratic form); true, its square root
  /// (a length in the metric, which the text calls it).
  bool sqrt_cost = false;
  double search_margin = 24.0;  ///< voxels around the two points' box that a search may use
  /// When no path through V_f joins two control points (a filament thinner than a voxel breaks
  /// apart in the threshold), the search is run again over every voxel, a step off V_f costing
  /// this times its length, so the path bridges the gap where it is shortest. 0: V_f only, as
  /// the paper (an error names the two points).
  double gap_cost = 1000.0;
};

/// A surface a beam curve lies on (a planar, ellipsoidal or cut-stroke section): voxels within
/// `band` of it are searched, and vertices are projected back onto it after each step.
struct Section {
  std::function<double(const Vec3&)> distance;  ///< unsigned, voxels
  std::function<Vec3(const Vec3&)> project;
  double band = 2.0;                             ///< voxels (paper: twice the voxel pitch)
};

/// A plane through `point` with unit `normal` as a Section.
Section plane_section(const Vec3& point, const Vec3& normal);

/// An ellipsoid about `centre` with semi-axes `radii[k]` along the unit `axes[k]` (Fig. 4g's
/// ellipsoidal section) as a Section: f(q) = |A (q - c)| is 1 on it, the distance is about
/// |f - 1| / |grad f|, and the projection radial from the centre.
Section ellipsoid_section(const Vec3& centre, const std::array<Vec3, 3>& axes, const Vec3& radii);

/// The voxel centres of the cheapest path from the voxel of `from` to that of `to` (both snapped
/// to the nearest voxel of V_f within 3 voxels), in order. Throws InputError naming the point
/// when it is not near V_f, or when no path joins them within the search box (through V_f, or
/// with gap_cost > 0 across it).
std::vector<Vec3> shortest_voxel_path(const Metric& m, const Vec3& from, const Vec3& to, const CurveOptions& opt = {},
                                      const Section* section = nullptr);
/// The path's cost by Eq. 11 (summed over its steps), as the search measured it.
double path_cost(const Metric& m, const std::vector<Vec3>& path, bool sqrt_cost = false);

/// Resampled at equal arc length, about `h` apart, both ends kept.
std::vector<Vec3> resample(const std::vector<Vec3>& polyline, double h);

/// Eq. 10: the smoothness 1/2 sum |L_c(p_i)|^2 over inner vertices plus alpha times the metric
/// length sum |d_i^T M_i d_i|, d_i = (p_{i+1} - p_i) / h, M_i the mean of the segment's ends.
double curve_energy(const Metric& m, const std::vector<Vec3>& p, double h, double alpha);

struct CurveFit {
  std::vector<Vec3> initial;  ///< the joined, resampled shortest paths
  std::vector<Vec3> points;   ///< after descent
  std::vector<int> fixed;     ///< vertices that are control points (kept in place)
  int iterations = 0;
  bool converged = false;     ///< the mean change fell below tolerance
  double initial_energy = 0.0, energy = 0.0;
};

/// The active curve through `control` (at least two points, in order). A vertex that would
/// leave V_f stays where it was; with a section, vertices are projected back onto it.
CurveFit fit_curve(const Metric& m, const std::vector<Vec3>& control, const CurveOptions& opt = {},
                   const Section* section = nullptr);

}  // namespace anthesis::ct
