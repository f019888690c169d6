#include "core/nurbs.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace anthesis::core {

NurbsCurve::NurbsCurve(std::vector<Vec3> control, std::vector<double> weights, std::vector<double> knots, int degree,
                       bool closed)
    : control_(std::move(control)), weights_(std::move(weights)), knots_(std::move(knots)), degree_(degree), closed_(false) {
  const int n = static_cast<int>(control_.size());
  if (degree < 1 || degree > 7) throw InputError("nurbs: degree = " + std::to_string(degree) + " is outside [1, 7]");
  if (n < degree + 1)
    throw InputError("nurbs: " + std::to_string(n) + " control points are too few for degree " + std::to_string(degree));
  if (static_cast<int>(weights_.size()) != n)
    throw InputError("nurbs: " + std::to_string(weights_.size()) + " weights for " + std::to_string(n) + " control points");
  if (static_cast<int>(knots_.size()) != n + degree + 1)
    throw InputError("nurbs: " + std::to_string(knots_.size()) + " knots, expected " + std::to_string(n + degree + 1));
  for (int i = 0; i < n; ++i) {
    if (!control_[i].allFinite()) throw InputError("nurbs: control point " + std::to_string(i) + " is not finite");
    if (!(weights_[i] > 0.0) || !std::isfinite(weights_[i]))
      throw InputError("nurbs: weight " + std::to_string(i) + " = " + std::to_string(weights_[i]) + " is not positive");
  }
  for (size_t i = 0; i < knots_.size(); ++i) {
    if (!std::isfinite(knots_[i])) throw InputError("nurbs: knot " + std::to_string(i) + " is not finite");
    if (i > 0 && knots_[i] < knots_[i - 1]) throw InputError("nurbs: knot " + std::to_string(i) + " decreases");
  }
  u0_ = knots_[degree];
  u1_ = knots_[n];
  if (!(u1_ > u0_)) throw InputError("nurbs: the knot domain [" + std::to_string(u0_) + ", " + std::to_string(u1_) + "] is empty");
  if (closed) {  // checked with t clamped, before t wraps
    double size = 0.0;
    for (const Vec3& p : control_) size = std::max(size, (p - control_.front()).norm());
    const double gap = (evaluate(1.0) - evaluate(0.0)).norm();
    if (gap > 1e-12 * std::max(size, 1e-300))
      throw InputError("nurbs: a closed curve ends " + std::to_string(gap) + " from its start");
    closed_ = true;
  }
}

NurbsCurve::NurbsCurve(const BSplineCurve& curve)
    : NurbsCurve(curve.control_points(), std::vector<double>(curve.control_points().size(), 1.0), curve.knots(), curve.degree(),
                 curve.type() == KnotType::Closed) {}

NurbsCurve NurbsCurve::clamped(std::vector<Vec3> control, std::vector<double> weights, int degree) {
  if (weights.empty()) weights.assign(control.size(), 1.0);
  // The knots of the clamped B-spline on as many points: one definition of "uniform clamped".
  std::vector<double> knots = BSplineCurve(std::vector<Vec3>(control.size(), Vec3::Zero()), KnotType::Clamped, degree).knots();
  return NurbsCurve(std::move(control), std::move(weights), std::move(knots), degree);
}

std::array<Vec3, 3> NurbsCurve::evaluate_all(double t, int order) const {
  t = closed_ ? t - std::floor(t) : std::clamp(t, 0.0, 1.0);
  const double range = u1_ - u0_;
  const BSplineBasis b = bspline_basis(knots_, degree_, u0_ + t * range, order);
  // Homogeneous point and weight with their derivatives, then the quotient rule (A4.2).
  std::array<Vec3, 3> a{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  std::array<double, 3> w{0.0, 0.0, 0.0};
  for (int j = 0; j <= degree_; ++j) {
    const int i = b.span - degree_ + j;
    for (int k = 0; k <= order; ++k) {
      a[k] += b.values[k][j] * weights_[i] * control_[i];
      w[k] += b.values[k][j] * weights_[i];
    }
  }
  std::array<Vec3, 3> c{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  c[0] = a[0] / w[0];
  if (order >= 1) c[1] = (a[1] - w[1] * c[0]) / w[0];
  if (order >= 2) c[2] = (a[2] - 2.0 * w[1] * c[1] - w[2] * c[0]) / w[0];
  // Chain rule for t -> u.
  c[1] *= range;
  c[2] *= range * range;
  return c;
}

Vec3 NurbsCurve::evaluate(double t) const { return evaluate_all(t, 0)[0]; }

Vec3 NurbsCurve::derivative(double t, int order) const {
  if (order < 1 || order > 2) throw InputError("nurbs: derivative order = " + std::to_string(order) + " is outside [1, 2]");
  return evaluate_all(t, order)[order];
}

std::vector<Vec3> NurbsCurve::sample(int count) const {
  if (count < 2) throw InputError("nurbs: sample count = " + std::to_string(count) + " is below 2");
  std::vector<Vec3> pts;
  pts.reserve(count);
  const int denom = closed_ ? count : count - 1;
  for (int i = 0; i < count; ++i) pts.push_back(evaluate(static_cast<double>(i) / denom));
  return pts;
}

Polyline NurbsCurve::polyline(int count) const {
  Polyline p;
  p.points = sample(count);
  p.closed = closed_;
  return p;
}

NurbsCurve nurbs_circle(const Vec3& center, double radius, const Vec3& normal, const Vec3& start) {
  if (!center.allFinite()) throw InputError("nurbs circle: the centre is not finite");
  if (!(radius > 0.0) || !std::isfinite(radius)) throw InputError("nurbs circle: radius = " + std::to_string(radius) + " is not positive");
  if (!(normal.norm() > 0.0) || !normal.allFinite()) throw InputError("nurbs circle: the normal is zero or not finite");
  const Vec3 z = normal.normalized();
  Vec3 x = start - start.dot(z) * z;
  x = x.norm() > 1e-12 * std::max(start.norm(), 1e-300) && start.allFinite() ? Vec3(x.normalized()) : any_perpendicular(z);
  const Vec3 y = z.cross(x);
  // Corners of the square about the circle and the midpoints of its sides, counter-clockwise
  // from +x; the corners carry weight cos(45 degrees).
  const double c[9][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}, {1, 0}};
  std::vector<Vec3> control;
  std::vector<double> weights;
  for (int i = 0; i < 9; ++i) {
    control.push_back(center + radius * (c[i][0] * x + c[i][1] * y));
    weights.push_back(i % 2 ? std::sqrt(0.5) : 1.0);
  }
  std::vector<double> knots = {0, 0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1, 1};
  return NurbsCurve(std::move(control), std::move(weights), std::move(knots), 2, true);
}

}  // namespace anthesis::core
