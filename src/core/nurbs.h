#pragma once
/// NURBS curves: rational B-splines with a weight a control point, on any knot vector. They
/// hold the profile curves of the scan paper's sweeping reconstruction (paper 003 Sec. 4.2):
/// clamped curves with 20 control points on leaf slices and exact circles on stem slices.
#include <array>
#include <vector>

#include "core/bspline.h"
#include "core/polyline.h"
#include "core/types.h"

namespace anthesis::core {

class NurbsCurve {
 public:
  /// A curve of degree p on n control points with n weights (all > 0) and n + p + 1
  /// non-decreasing knots; its domain [knots[p], knots[n]] is mapped onto t in [0, 1]. A
  /// `closed` curve must end where it starts (to 1e-12 of its control polygon's size); t then
  /// wraps around instead of being clamped. Throws InputError naming the first bad input.
  NurbsCurve(std::vector<Vec3> control, std::vector<double> weights, std::vector<double> knots, int degree,
             bool closed = false);
  /// The same curve as a B-spline (all weights 1); closed B-splines stay closed and C2.
  explicit NurbsCurve(const BSplineCurve& curve);
  /// A clamped curve with uniform interior knots (the knots of a clamped BSplineCurve), passing
  /// through the first and last control points; `weights` empty means all 1.
  static NurbsCurve clamped(std::vector<Vec3> control, std::vector<double> weights = {}, int degree = 3);

  Vec3 evaluate(double t) const;                   ///< t in [0, 1]
  Vec3 derivative(double t, int order = 1) const;  ///< d^order C / dt^order, order 1 or 2
  /// `count` points at evenly spaced parameters; for closed curves the end is not repeated.
  std::vector<Vec3> sample(int count) const;
  Polyline polyline(int count) const;

  int degree() const { return degree_; }
  bool closed() const { return closed_; }
  const std::vector<Vec3>& control_points() const { return control_; }
  const std::vector<double>& weights() const { return weights_; }
  const std::vector<double>& knots() const { return knots_; }

 private:
  std::vector<Vec3> control_;
  std::vector<double> weights_;
  std::vector<double> knots_;
  int degree_;
  bool closed_;
  double u0_, u1_;  ///< the knot domain
  /// Point and derivatives up to `order` with respect to t (Piegl & Tiller A4.2).
  std::array<Vec3, 3> evaluate_all(double t, int order) const;
};

/// The exact circle of `radius` (metres, > 0) about `center` in the plane through it normal to
/// `normal`, as a closed quadratic NURBS of 9 control points (four 90-degree arcs, weights 1 and
/// sqrt(2)/2; Piegl & Tiller 7.5): the stem profile of paper 003 Sec. 4.2. It starts at
/// center + radius * x, where x is `start` made perpendicular to the normal (any perpendicular
/// when `start` is zero or parallel to it), and runs counter-clockwise seen from the normal's
/// tip. It is C1 in t, and not at constant speed (rational parameterisation).
NurbsCurve nurbs_circle(const Vec3& center, double radius, const Vec3& normal = Vec3::UnitZ(),
                        const Vec3& start = Vec3::Zero());

}  // namespace anthesis::core
