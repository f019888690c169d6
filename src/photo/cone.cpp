// Cone fitting (paper 001, Sec. 4.1): the constrained ellipse through the tips, algebraically
// over the direction of its minor axis, then geometrically (orthogonal distances).
#include "photo/cone.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/optimize.h"

namespace anthesis::photo {

namespace {

struct Shape {
  double phi = 0, t = 0, a = 1, b = 1;  // minor-axis angle, centre offset along it, semi-axes
};

Vec2 dir(double phi) { return Vec2(std::cos(phi), std::sin(phi)); }
Vec2 perp(double phi) { return Vec2(-std::sin(phi), std::cos(phi)); }

// The algebraic fit for one minor-axis direction: A X^2 + C Y^2 + D Y = 1 in the frame of o
// (X along the major axis, Y along the minor), then its Sampson distances' sum of squares.
bool algebraic(const std::vector<Vec2>& tips, const Vec2& o, double phi, Shape& s, double& cost) {
  const Vec2 u = dir(phi), v = perp(phi);
  Eigen::MatrixXd m(static_cast<Eigen::Index>(tips.size()), 3);
  for (size_t i = 0; i < tips.size(); ++i) {
    const Vec2 d = tips[i] - o;
    const double x = d.dot(v), y = d.dot(u);
    m.row(static_cast<Eigen::Index>(i)) << x * x, y * y, y;
  }
  const Eigen::Vector3d k = m.colPivHouseholderQr().solve(Eigen::VectorXd::Ones(m.rows()));
  const double A = k[0], C = k[1], D = k[2];
  if (!(A > 0 && C > 0)) return false;
  const double K = 1.0 + D * D / (4.0 * C);
  s.phi = phi;
  s.t = -D / (2.0 * C);
  s.a = std::sqrt(K / A);
  s.b = std::sqrt(K / C);
  if (s.b > s.a * 1.0001) return false;
  cost = 0;
  for (size_t i = 0; i < tips.size(); ++i) {
    const Vec2 d = tips[i] - o;
    const double x = d.dot(v), y = d.dot(u);
    const double f = A * x * x + C * y * y + D * y - 1.0;
    const double g = std::hypot(2 * A * x, 2 * C * y + D);
    cost += f * f / std::max(g * g, 1e-300);
  }
  return true;
}

Vec3 axis_of(const Shape& s, bool flip) {
  const double c = std::clamp(s.b / s.a, 0.0, 1.0);
  const double sn = std::sqrt(std::max(0.0, 1.0 - c * c));
  const Vec2 d = (s.t < 0 ? -1.0 : 1.0) * dir(s.phi);
  return Vec3(sn * d.x(), -sn * d.y(), flip ? -c : c);
}

// A tip's offset from its point at angle `th` on the ellipse of shape s = (phi, t, a, b), and
// its derivatives by the shape (2 x 4, row-major) and by the angle (2 x 1) where asked.
void tip_residual(const Vec2& o, const double* s, double th, const Vec2& p, double* r, double* js, double* jt) {
  const Vec2 u = dir(s[0]), v = perp(s[0]);
  const double c = std::cos(th), sn = std::sin(th);
  const Vec2 q = o + s[1] * u + s[2] * c * v + s[3] * sn * u;
  r[0] = q.x() - p.x();
  r[1] = q.y() - p.y();
  if (js) {
    const Vec2 dphi = (s[1] + s[3] * sn) * v - s[2] * c * u;
    const Vec2 cols[4] = {dphi, u, c * v, sn * u};
    for (int k = 0; k < 4; ++k) js[k] = cols[k].x(), js[4 + k] = cols[k].y();
  }
  if (jt) {
    const Vec2 d = -s[2] * sn * v + s[3] * c * u;
    jt[0] = d.x();
    jt[1] = d.y();
  }
}

// One standard deviation of R's direction, degrees: the covariance of (phi, t, a, b) from the
// Jacobian of all residuals at the solution, with the noise the residuals show (or the floor),
// carried to R.
double axis_uncertainty(const std::vector<Vec2>& tips, const Vec2& o, const Shape& s, const std::vector<double>& theta, double final_cost,
                        const ConeOptions& opt) {
  const size_t n = tips.size();
  const double shape[4] = {s.phi, s.t, s.a, s.b};
  const Eigen::Index p = static_cast<Eigen::Index>(4 + n);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(2 * n), p);
  for (size_t i = 0; i < n; ++i) {
    double r[2], js[8], jt[2];
    tip_residual(o, shape, theta[i], tips[i], r, js, jt);
    for (int row = 0; row < 2; ++row) {
      for (int k = 0; k < 4; ++k) J(static_cast<Eigen::Index>(2 * i + row), k) = js[row * 4 + k];
      J(static_cast<Eigen::Index>(2 * i + row), static_cast<Eigen::Index>(4 + i)) = jt[row];
    }
  }
  const double dof = static_cast<double>(n) - 4.0;
  const double noise2 = std::max(dof > 0 ? 2.0 * final_cost / dof : 0.0, opt.min_noise * opt.min_noise);
  const Eigen::MatrixXd cov = noise2 * (J.transpose() * J).completeOrthogonalDecomposition().pseudoInverse();
  Eigen::Matrix<double, 3, 4> G;
  for (int k = 0; k < 4; ++k) {
    const double h = k == 0 ? 1e-5 : 1e-5 * std::max(1.0, s.a);
    Shape lo_s = s, hi_s = s;
    double* lo_v[4] = {&lo_s.phi, &lo_s.t, &lo_s.a, &lo_s.b};
    double* hi_v[4] = {&hi_s.phi, &hi_s.t, &hi_s.a, &hi_s.b};
    *lo_v[k] -= h;
    *hi_v[k] += h;
    G.col(k) = (axis_of(hi_s, opt.flip_tilt) - axis_of(lo_s, opt.flip_tilt)) / (2 * h);
  }
  const Eigen::Matrix3d cov_r = G * cov.topLeftCorner(4, 4) * G.transpose();
  return std::min(90.0, std::sqrt(std::max(0.0, cov_r.trace())) * 180.0 / M_PI);
}

}  // namespace

Cone fit_cone(const std::vector<Vec2>& tips, const Vec2& o, const ConeOptions& opt) {
  if (tips.size() < 4)
    throw InputError("cone: " + std::to_string(tips.size()) + " petal tips found; the cone needs at least 4 (Sec. 4.1)");
  for (const Vec2& p : tips)
    if (!p.allFinite()) throw InputError("cone: a petal tip is not finite");
  if (!o.allFinite()) throw InputError("cone: the centre is not finite");
  if (opt.max_iterations < 1 || opt.max_iterations > 10000) throw InputError("cone.max_iterations = " + std::to_string(opt.max_iterations) + " is outside [1, 10000]");
  if (!(opt.min_noise >= 0)) throw InputError("cone.min_noise must be >= 0");

  // Start: the best algebraic ellipse over minor-axis directions a degree apart.
  Shape best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 180; ++k) {
    Shape s;
    double c = 0;
    if (algebraic(tips, o, k * M_PI / 180.0, s, c) && c < best_cost) best_cost = c, best = s;
  }
  if (!std::isfinite(best_cost)) {
    // No ellipse with its minor axis through o: the tips' circle about their mean, seen front on.
    Vec2 m = Vec2::Zero();
    for (const Vec2& p : tips) m += p;
    m /= static_cast<double>(tips.size());
    double r = 0;
    for (const Vec2& p : tips) r += (p - m).norm();
    best.a = best.b = std::max(1e-3, r / static_cast<double>(tips.size()));
    const Vec2 d = m - o;
    best.phi = std::atan2(d.y(), d.x());
    best.t = d.norm();
  }

  // Refinement: orthogonal distance regression, each tip with its own angle on the ellipse.
  const size_t n = tips.size();
  double shape[4] = {best.phi, best.t, best.a, best.b};
  std::vector<double> theta(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec2 d = tips[i] - o;
    theta[i] = std::atan2((d.dot(dir(best.phi)) - best.t) / best.b, d.dot(perp(best.phi)) / best.a);
  }
  core::LeastSquaresProblem problem;
  const int sb = problem.add_parameter_block(shape, 4);
  problem.set_bounds(sb, 2, 1e-6, std::numeric_limits<double>::infinity());
  problem.set_bounds(sb, 3, 1e-6, std::numeric_limits<double>::infinity());
  auto residual = [&o](const double* s, double th, const Vec2& p, double* r, double* js, double* jt) { tip_residual(o, s, th, p, r, js, jt); };
  for (size_t i = 0; i < n; ++i) {
    const int tb = problem.add_parameter_block(&theta[i], 1);
    const Vec2 p = tips[i];
    problem.add_residual_block(2, {sb, tb}, [residual, p](const double* const* x, double* r, double** j) {
      residual(x[0], x[1][0], p, r, j ? j[0] : nullptr, j ? j[1] : nullptr);
      return true;
    });
  }
  core::LeastSquaresOptions lo;
  lo.max_iterations = opt.max_iterations;
  const core::LeastSquaresResult res = problem.solve(lo);

  Shape s{shape[0], shape[1], shape[2], shape[3]};
  if (s.b > s.a) {
    // The refinement crossed to a minor axis across o: near a front view the two are one circle.
    s.b = s.a;
  }
  Cone out;
  out.apex = o;
  out.tips = static_cast<int>(n);
  out.iterations = res.iterations;
  out.converged = res.converged;
  out.major = s.a;
  out.minor = s.b;
  out.minor_direction = (s.t < 0 ? -1.0 : 1.0) * dir(s.phi);
  out.ellipse_centre = o + s.t * dir(s.phi);
  out.axis = axis_of(s, opt.flip_tilt);
  const double cos_tilt = std::clamp(s.b / s.a, 0.0, 1.0);
  out.tilt = std::acos(cos_tilt) * 180.0 / M_PI;
  const double sin_tilt = std::sqrt(std::max(0.0, 1.0 - cos_tilt * cos_tilt));
  out.height = sin_tilt > 1e-9 ? std::abs(s.t) / sin_tilt : 0.0;
  out.rms = std::sqrt(2.0 * res.final_cost / static_cast<double>(n));

  out.axis_uncertainty = axis_uncertainty(tips, o, s, theta, res.final_cost, opt);
  return out;
}

std::vector<Vec2> cone_ellipse(const Cone& c, int n) {
  std::vector<Vec2> out;
  const Vec2 u = c.minor_direction;
  const Vec2 v(-u.y(), u.x());
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    out.push_back(c.ellipse_centre + c.major * std::cos(a) * v + c.minor * std::sin(a) * u);
  }
  return out;
}

}  // namespace anthesis::photo
