#pragma once
/// Least-squares fitting of B-spline curves to ordered points, and of circles to planar ones:
/// the profile and skeleton curves of the reconstruction pipelines (paper 003 Sec. 4.2 fits a
/// clamped curve of 20 control points to each leaf slice and a circle to each stem slice).
#include <vector>

#include "core/bspline.h"
#include "core/nurbs.h"
#include "core/types.h"

namespace anthesis::core {

/// How the points' curve parameters are first chosen (Piegl & Tiller 9.2.1; Lee 1989).
enum class Parameterization {
  ChordLength,  ///< spacing proportional to the distance between neighbours
  Centripetal,  ///< proportional to its square root: steadier through sharp turns
  Uniform,      ///< equal spacing
};

struct CurveFitOptions {
  int control_points = 20;  ///< distinct control points (a closed curve's are not repeated); 20 in paper 003
  int degree = 3;           ///< polynomial degree, 1 to 7
  KnotType type = KnotType::Clamped;  ///< Clamped or Open for an open run of points, Closed for a loop
  Parameterization parameterization = Parameterization::ChordLength;
  /// Given parameters in [0, 1], one a point (non-decreasing for open curves); replaces the
  /// parameterization when not empty.
  std::vector<double> parameters = {};
  /// Per-point weights (>= 0) of the data term, or empty for all 1: paper 003 Sec. 4.2 weights
  /// the points near a leaf's boundary more.
  std::vector<double> weights = {};
  /// Weight of the bending energy, the integral of |C''(t)|^2 over t in [0, 1], against the
  /// weighted mean squared distance (both in m^2; dimensionless); 0 for none; needs degree >= 2.
  double smoothing = 0.0;
  /// Clamped curves only: the curve starts at the first point and ends at the last exactly.
  bool fix_ends = false;
  /// Parameter corrections: each point's parameter moves to its nearest point on the curve
  /// (Newton steps; an open run's end points keep the curve's ends) and the curve is refitted
  /// to those distances by a damped Gauss-Newton step; 0 keeps the first parameters. On data
  /// from a curve of the same knots the error falls below 1e-12 in about ten.
  int correction_iterations = 0;
  /// Corrections stop early when the root of what is minimised (the weighted RMS distance,
  /// with the bending energy added) improves by less than this fraction.
  double correction_tolerance = 1e-12;
};

/// A fitted curve and how well it fits; errors are the distances |C(t_k) - Q_k| at the final
/// parameters, metres: after corrections, the distances from the points to the curve.
struct CurveFit {
  BSplineCurve curve;
  std::vector<double> parameters;  ///< t in [0, 1] of each point
  double rms_error = 0.0;          ///< metres, unweighted
  double max_error = 0.0;          ///< metres
  int iterations = 0;              ///< parameter corrections done
  /// The data left the least-squares system singular (a knot span without points and no
  /// smoothing): a bending energy of 1e-9 of the data term's scale was added to settle it.
  bool regularized = false;
};

/// Fits a B-spline curve to ordered points in the least-squares sense. Throws InputError when
/// the options are out of range or there are fewer points than control points.
CurveFit fit_bspline_curve(const std::vector<Vec3>& points, const CurveFitOptions& opt = {});

/// A circle fitted to points near a plane; errors are distances from the points to the circle.
struct CircleFit {
  Vec3 center = Vec3::Zero();    ///< metres
  Vec3 normal = Vec3::UnitZ();   ///< unit normal of the fitted plane (the points' least spread)
  double radius = 0.0;           ///< metres
  Vec3 start = Vec3::UnitX();    ///< unit, in the plane, from the centre toward the first point
  double rms_error = 0.0;        ///< metres
  double max_error = 0.0;        ///< metres
  int iterations = 0;            ///< Gauss-Newton steps on the geometric distance
  bool converged = false;
  /// The circle as an exact NURBS (nurbs_circle) that starts nearest the first point.
  NurbsCurve curve() const;
};

/// Least-squares circle through three or more points: the plane by PCA, an algebraic fit in it
/// (Kasa 1976) refined by Gauss-Newton on the geometric distances in the plane. Throws
/// InputError on fewer than three points or collinear ones.
CircleFit fit_circle(const std::vector<Vec3>& points, int max_iterations = 50);

}  // namespace anthesis::core
