#include "core/curve_fit.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/check.h"
#include "core/error.h"
#include "core/point_cloud.h"

namespace anthesis::core {

namespace {

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on the Legendre polynomial).
void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(n, 0.0);
  w.assign(n, 0.0);
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = 0.0;
      for (int j = 0; j < n; ++j) {
        const double p2 = p1;
        p1 = p0;
        p0 = ((2.0 * j + 1.0) * z * p1 - j * p2) / (j + 1);
      }
      dp = n * (z * p0 - p1) / (z * z - 1.0);
      const double dz = p0 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    x[i] = -z;
    x[n - 1 - i] = z;
    w[i] = w[n - 1 - i] = 2.0 / ((1.0 - z * z) * dp * dp);
  }
}

/// The fixed part of a fit: knots, the map from the curve's (possibly repeated) control points
/// to the unknowns, and the bending-energy matrix.
struct Layout {
  int n = 0;          ///< unknown control points
  int degree = 3;
  KnotType type = KnotType::Clamped;
  std::vector<double> knots;
  int expanded = 0;   ///< control points of the curve, with a closed curve's repeats
  double u0 = 0.0, u1 = 1.0;
  Eigen::MatrixXd bending;  ///< integral over t in [0, 1] of N_i''(t) N_j''(t)

  int column(int j) const { return j % n; }
  double knot_value(double t) const { return u0 + t * (u1 - u0); }
};

Layout make_layout(const CurveFitOptions& opt) {
  Layout l;
  l.n = opt.control_points;
  l.degree = opt.degree;
  l.type = opt.type;
  // The knots BSplineCurve gives to this many points, so the fit is its curve exactly.
  const BSplineCurve shape(std::vector<Vec3>(static_cast<size_t>(l.n), Vec3::Zero()), opt.type, opt.degree);
  l.knots = shape.knots();
  l.expanded = static_cast<int>(shape.control_points().size());
  l.u0 = l.knots[l.degree];
  l.u1 = l.knots[l.expanded];
  l.bending = Eigen::MatrixXd::Zero(l.n, l.n);
  if (l.degree >= 2) {
    // C'' is a polynomial of degree p - 2 on each span: p Gauss points integrate its square
    // exactly. d/dt = (u1 - u0) d/du and dt = du / (u1 - u0).
    std::vector<double> gx, gw;
    gauss_legendre(l.degree, gx, gw);
    const double range = l.u1 - l.u0;
    for (int s = l.degree; s < l.expanded; ++s) {
      const double a = l.knots[s], b = l.knots[s + 1];
      if (!(b > a)) continue;
      for (size_t g = 0; g < gx.size(); ++g) {
        const double u = 0.5 * (a + b) + 0.5 * (b - a) * gx[g];
        const double weight = 0.5 * (b - a) * gw[g] / range * std::pow(range, 4);
        const BSplineBasis basis = bspline_basis(l.knots, l.degree, u, 2);
        for (int i = 0; i <= l.degree; ++i)
          for (int j = 0; j <= l.degree; ++j)
            l.bending(l.column(basis.span - l.degree + i), l.column(basis.span - l.degree + j)) +=
                weight * basis.values[2][i] * basis.values[2][j];
      }
    }
  }
  return l;
}

/// Second differences of the control points (wrapping for closed curves): the settling term
/// when the data leave the system singular; it works for degree 1 too.
Eigen::MatrixXd difference_penalty(const Layout& l) {
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(l.n, l.n);
  const bool closed = l.type == KnotType::Closed;
  for (int i = 0; i < l.n; ++i) {
    if (!closed && (i == 0 || i == l.n - 1)) continue;
    const int a = (i + l.n - 1) % l.n, b = (i + 1) % l.n;
    Eigen::VectorXd row = Eigen::VectorXd::Zero(l.n);
    row[a] += 1.0;
    row[i] -= 2.0;
    row[b] += 1.0;
    d += row * row.transpose();
  }
  if (d.trace() == 0.0) d = Eigen::MatrixXd::Identity(l.n, l.n);
  return d;
}

struct Solved {
  std::vector<Vec3> control;
  bool regularized = false;
};

/// The control points minimising the weighted sum of e_k^T M_k e_k, e_k = C(t_k) - q_k, plus
/// the bending energy; M_k is the identity when `metric` is null. The three coordinates are
/// coupled by the M_k, so the unknowns are the 3n coordinates.
Solved solve(const Layout& l, const std::vector<Vec3>& q, const std::vector<double>& weight, const std::vector<double>& t,
             const CurveFitOptions& opt, const std::vector<Mat3>* metric = nullptr) {
  const size_t m = q.size();
  double total = 0.0;
  for (double w : weight) total += w;
  const int n3 = 3 * l.n;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n3, n3);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n3);
  for (size_t k = 0; k < m; ++k) {
    if (weight[k] == 0.0) continue;
    const BSplineBasis b = bspline_basis(l.knots, l.degree, l.knot_value(t[k]), 0);
    const Mat3 mk = (weight[k] / total) * (metric ? (*metric)[k] : Mat3::Identity());
    const Vec3 mq = mk * q[k];
    for (int i = 0; i <= l.degree; ++i) {
      const int ci = 3 * l.column(b.span - l.degree + i);
      rhs.segment<3>(ci) += b.values[0][i] * mq;
      for (int j = 0; j <= l.degree; ++j)
        a.block<3, 3>(ci, 3 * l.column(b.span - l.degree + j)) += (b.values[0][i] * b.values[0][j]) * mk;
    }
  }
  auto add_coordinatewise = [&](Eigen::MatrixXd& to, const Eigen::MatrixXd& by, double scale) {
    for (int i = 0; i < l.n; ++i)
      for (int j = 0; j < l.n; ++j)
        if (by(i, j) != 0.0) to.block<3, 3>(3 * i, 3 * j) += (scale * by(i, j)) * Mat3::Identity();
  };
  if (opt.smoothing > 0.0) add_coordinatewise(a, l.bending, opt.smoothing);

  // Fixed ends are known; the others are solved for.
  std::vector<int> free;
  Eigen::VectorXd known = Eigen::VectorXd::Zero(n3);
  for (int i = 0; i < l.n; ++i) {
    if (opt.fix_ends && (i == 0 || i == l.n - 1)) {
      known.segment<3>(3 * i) = i == 0 ? q.front() : q.back();
    } else {
      for (int c = 0; c < 3; ++c) free.push_back(3 * i + c);
    }
  }
  const int nf = static_cast<int>(free.size());
  auto reduced = [&](const Eigen::MatrixXd& full, Eigen::MatrixXd& af, Eigen::VectorXd& bf) {
    const Eigen::VectorXd r = rhs - full * known;
    af.resize(nf, nf);
    bf.resize(nf);
    for (int i = 0; i < nf; ++i) {
      bf[i] = r[free[i]];
      for (int j = 0; j < nf; ++j) af(i, j) = full(free[i], free[j]);
    }
  };
  Eigen::MatrixXd af;
  Eigen::VectorXd bf;
  reduced(a, af, bf);
  Solved out;
  Eigen::LDLT<Eigen::MatrixXd> ldlt(af);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-13)) {
    // A knot span without data: settle it with a little bending, scaled to the data term.
    const Eigen::MatrixXd pen = difference_penalty(l);
    Eigen::MatrixXd settled = a;
    add_coordinatewise(settled, pen, 1e-9 * std::max(a.trace(), 1e-300) / (3.0 * pen.trace()));
    reduced(settled, af, bf);
    ldlt.compute(af);
    out.regularized = true;
  }
  const Eigen::VectorXd x = ldlt.solve(bf);
  Eigen::VectorXd all = known;
  for (int i = 0; i < nf; ++i) all[free[i]] = x[i];
  out.control.resize(static_cast<size_t>(l.n));
  for (int i = 0; i < l.n; ++i) out.control[static_cast<size_t>(i)] = all.segment<3>(3 * i);
  return out;
}

/// First parameters from the spacing of the points; a closed run includes its closing gap.
std::vector<double> initial_parameters(const std::vector<Vec3>& q, const CurveFitOptions& opt) {
  if (!opt.parameters.empty()) return opt.parameters;
  const size_t m = q.size();
  const bool closed = opt.type == KnotType::Closed;
  auto step = [&](const Vec3& a, const Vec3& b) {
    switch (opt.parameterization) {
      case Parameterization::Uniform: return 1.0;
      case Parameterization::Centripetal: return std::sqrt((b - a).norm());
      case Parameterization::ChordLength: break;
    }
    return (b - a).norm();
  };
  std::vector<double> s(m, 0.0);
  for (size_t k = 1; k < m; ++k) s[k] = s[k - 1] + step(q[k - 1], q[k]);
  const double total = closed ? s[m - 1] + step(q[m - 1], q[0]) : s[m - 1];
  if (!(total > 0.0)) throw InputError("curve fit: all " + std::to_string(m) + " points coincide");
  for (size_t k = 0; k < m; ++k) s[k] /= total;
  if (!closed) s[m - 1] = 1.0;
  return s;
}

/// Newton steps from t toward the parameter of the curve point nearest to q, never moving to
/// a farther point; closed curves wrap around.
double project(const BSplineCurve& c, const Vec3& q, double t, bool closed, double max_step) {
  auto wrap = [&](double x) { return closed ? x - std::floor(x) : std::clamp(x, 0.0, 1.0); };
  double best = (c.evaluate(t) - q).squaredNorm();
  for (int it = 0; it < 20; ++it) {
    const Vec3 r = c.evaluate(t) - q, d1 = c.derivative(t, 1), d2 = c.derivative(t, 2);
    const double f = r.dot(d1);
    const double newton = d1.squaredNorm() + r.dot(d2);
    // Newton where the squared distance is convex in t, Gauss-Newton where it is not.
    const double fp = newton > 0.0 ? newton : d1.squaredNorm();
    if (!(fp > 0.0)) break;
    double step = std::clamp(-f / fp, -max_step, max_step);
    bool moved = false;
    for (int half = 0; half < 30 && std::abs(step) > 1e-17; ++half, step *= 0.5) {
      const double tn = wrap(t + step);
      const double e = (c.evaluate(tn) - q).squaredNorm();
      if (e < best) {
        best = e;
        moved = std::abs(tn - t) > 1e-15;
        t = tn;
        break;
      }
    }
    if (!moved) break;
  }
  return t;
}

/// Throws InputError naming the first option or point out of range.
void check_fit(const std::vector<Vec3>& points, const CurveFitOptions& opt) {
  require_range("curve fit: degree", opt.degree, 1, 7);
  const bool closed = opt.type == KnotType::Closed;
  require_range("curve fit: control_points", opt.control_points, closed ? opt.degree : opt.degree + 1, 1e6);
  const size_t m = points.size();
  if (m < static_cast<size_t>(opt.control_points))
    throw InputError("curve fit: " + std::to_string(m) + " points are fewer than control_points = " + std::to_string(opt.control_points));
  for (size_t k = 0; k < m; ++k)
    if (!points[k].allFinite()) throw InputError("curve fit: point " + std::to_string(k) + " is not finite");
  require_range("curve fit: smoothing", opt.smoothing, 0.0, 1e300);
  if (opt.smoothing > 0.0 && opt.degree < 2) throw InputError("curve fit: smoothing needs degree >= 2, not 1");
  require_range("curve fit: correction_iterations", opt.correction_iterations, 0, 1e6);
  require_range("curve fit: correction_tolerance", opt.correction_tolerance, 0.0, 1.0);
  if (opt.fix_ends && opt.type != KnotType::Clamped) throw InputError("curve fit: fix_ends needs a clamped curve");
  if (!opt.weights.empty()) {
    if (opt.weights.size() != m)
      throw InputError("curve fit: " + std::to_string(opt.weights.size()) + " weights for " + std::to_string(m) + " points");
    double sum = 0.0;
    for (size_t k = 0; k < m; ++k) {
      require_range("curve fit: weights[" + std::to_string(k) + "]", opt.weights[k], 0.0, 1e300);
      sum += opt.weights[k];
    }
    if (!(sum > 0.0)) throw InputError("curve fit: every weight is 0");
  }
  if (!opt.parameters.empty()) {
    if (opt.parameters.size() != m)
      throw InputError("curve fit: " + std::to_string(opt.parameters.size()) + " parameters for " + std::to_string(m) + " points");
    for (size_t k = 0; k < m; ++k) {
      require_range("curve fit: parameters[" + std::to_string(k) + "]", opt.parameters[k], 0.0, 1.0);
      if (!closed && k > 0 && opt.parameters[k] < opt.parameters[k - 1])
        throw InputError("curve fit: parameters[" + std::to_string(k) + "] = " + std::to_string(opt.parameters[k]) + " decreases");
    }
  }
}

/// One fit's data and what it minimises: the weighted mean squared distance plus the bending
/// energy.
struct Problem {
  const std::vector<Vec3>& points;
  const CurveFitOptions& opt;
  Layout layout;
  std::vector<double> weight;
  double weight_sum = 0.0;
  bool closed = false;
  double max_step = 1.0;  ///< of a projection: one knot span, so no point jumps to another fold

  Problem(const std::vector<Vec3>& p, const CurveFitOptions& o)
      : points(p), opt(o), layout(make_layout(o)), weight(o.weights.empty() ? std::vector<double>(p.size(), 1.0) : o.weights),
        closed(o.type == KnotType::Closed), max_step(1.0 / std::max(1, layout.expanded - layout.degree)) {
    for (double w : weight) weight_sum += w;
  }

  /// An open run's end points keep the curve's ends: projected, they would slide inward, and
  /// the curve shrink back along itself iteration after iteration.
  bool held(size_t k) const { return !closed && (k == 0 || k + 1 == points.size()); }

  void project_all(const BSplineCurve& c, std::vector<double>& t) const {
    for (size_t k = 0; k < points.size(); ++k)
      if (!held(k)) t[k] = project(c, points[k], t[k], closed, max_step);
  }

  double objective(const CurveFit& f) const {
    double data = 0.0;
    for (size_t k = 0; k < points.size(); ++k) data += weight[k] * (f.curve.evaluate(f.parameters[k]) - points[k]).squaredNorm();
    double bend = 0.0;
    if (opt.smoothing > 0.0) {
      const std::vector<Vec3>& c = f.curve.control_points();  // the first n are the unknowns
      for (int i = 0; i < layout.n; ++i)
        for (int j = 0; j < layout.n; ++j) bend += layout.bending(i, j) * c[static_cast<size_t>(i)].dot(c[static_cast<size_t>(j)]);
    }
    return data / weight_sum + opt.smoothing * bend;
  }

  /// The unweighted errors of f's curve at f's parameters.
  void measure(CurveFit& f) const {
    double sum = 0.0;
    f.max_error = 0.0;
    for (size_t k = 0; k < points.size(); ++k) {
      const double e = (f.curve.evaluate(f.parameters[k]) - points[k]).norm();
      sum += e * e;
      f.max_error = std::max(f.max_error, e);
    }
    f.rms_error = std::sqrt(sum / static_cast<double>(points.size()));
  }

  /// The least-squares curve for parameters t (and the metric of solve), measured there.
  CurveFit fit_at(std::vector<double> t, const std::vector<Mat3>* metric = nullptr) const {
    Solved s = solve(layout, points, weight, t, opt, metric);
    CurveFit f{BSplineCurve(std::move(s.control), opt.type, opt.degree), std::move(t), 0.0, 0.0, 0, s.regularized};
    measure(f);
    return f;
  }
};

/// Parameter corrections: Gauss-Newton on the distances to the curve. At a nearest point the
/// error is normal to the curve, and to first order only its normal part changes when the
/// parameter moves with the curve, so each refit weighs the normal part fully and the
/// tangential part by mu (the tangent distance step of Wang, Pottmann & Liu 2006, cited for
/// the profiles of paper 003 Sec. 4.2). mu = 1 is the plain refit at the projected parameters
/// (Hoschek 1988), slower but steadier: mu grows toward it when a step fails and shrinks again
/// after a success.
void correct(const Problem& pr, CurveFit& fit) {
  const size_t m = pr.points.size();
  // From here on the errors are distances to the curve: parameters of the nearest points.
  pr.project_all(fit.curve, fit.parameters);
  pr.measure(fit);
  double value = pr.objective(fit);
  double mu = 1e-2;
  std::vector<Mat3> along(m), metric(m);  // projectors onto the tangents; the weighting
  for (int it = 0; it < pr.opt.correction_iterations; ++it) {
    for (size_t k = 0; k < m; ++k) {
      const Vec3 d = fit.curve.derivative(fit.parameters[k], 1);
      const double len2 = d.squaredNorm();
      along[k] = !pr.held(k) && len2 > 0.0 ? Mat3(d * d.transpose() / len2) : Mat3::Zero();
    }
    bool improved = false;
    for (;;) {  // tried with growing mu until the objective falls
      for (size_t k = 0; k < m; ++k) metric[k] = Mat3::Identity() - (1.0 - mu) * along[k];
      CurveFit next = pr.fit_at(fit.parameters, &metric);
      pr.project_all(next.curve, next.parameters);
      const double v = pr.objective(next);
      if (v < value) {
        // The tolerance is on the RMS-like root of the objective.
        improved = std::sqrt(value) - std::sqrt(v) > pr.opt.correction_tolerance * std::sqrt(value);
        value = v;
        pr.measure(next);
        next.iterations = it + 1;
        next.regularized = next.regularized || fit.regularized;
        fit = std::move(next);
        mu = std::max(1e-6, 0.1 * mu);
        break;
      }
      if (mu >= 1.0) break;
      mu = std::min(1.0, 10.0 * mu);
    }
    if (!improved) break;
  }
}

}  // namespace

CurveFit fit_bspline_curve(const std::vector<Vec3>& points, const CurveFitOptions& opt) {
  check_fit(points, opt);
  const Problem pr(points, opt);
  CurveFit fit = pr.fit_at(initial_parameters(points, opt));
  if (opt.correction_iterations > 0) correct(pr, fit);
  return fit;
}

NurbsCurve CircleFit::curve() const { return nurbs_circle(center, radius, normal, start); }

CircleFit fit_circle(const std::vector<Vec3>& points, int max_iterations) {
  if (points.size() < 3) throw InputError("circle fit: " + std::to_string(points.size()) + " points are fewer than 3");
  for (size_t k = 0; k < points.size(); ++k)
    if (!points[k].allFinite()) throw InputError("circle fit: point " + std::to_string(k) + " is not finite");
  require_range("circle fit: max_iterations", max_iterations, 0, 1e6);
  const PrincipalAxes pca = principal_axes(points);
  if (!(pca.eigenvalues[1] > 1e-12 * pca.eigenvalues[0]) || !(pca.eigenvalues[0] > 0.0))
    throw InputError("circle fit: the points are collinear");
  const Vec3 ex = pca.axes.col(0), ey = pca.axes.col(1);
  const size_t m = points.size();
  std::vector<Vec2> xy(m);
  for (size_t k = 0; k < m; ++k) xy[k] = Vec2((points[k] - pca.centroid).dot(ex), (points[k] - pca.centroid).dot(ey));
  // Kasa: x^2 + y^2 + D x + E y + F = 0 in the least-squares sense.
  Eigen::MatrixXd a(m, 3);
  Eigen::VectorXd b(m);
  for (size_t k = 0; k < m; ++k) {
    a.row(static_cast<Eigen::Index>(k)) << xy[k].x(), xy[k].y(), 1.0;
    b[static_cast<Eigen::Index>(k)] = -xy[k].squaredNorm();
  }
  const Eigen::Vector3d def = a.colPivHouseholderQr().solve(b);
  Vec2 c(-0.5 * def[0], -0.5 * def[1]);
  double r = std::sqrt(std::max(0.0, c.squaredNorm() - def[2]));
  CircleFit fit;
  // Gauss-Newton on r_k = |x_k - c| - r.
  const double scale = std::sqrt(pca.eigenvalues[0]);
  for (int it = 0; it < max_iterations; ++it) {
    Eigen::MatrixXd j(m, 3);
    Eigen::VectorXd res(m);
    for (size_t k = 0; k < m; ++k) {
      const Vec2 d = xy[k] - c;
      const double len = d.norm();
      const Vec2 u = len > 0.0 ? Vec2(d / len) : Vec2(1, 0);
      j.row(static_cast<Eigen::Index>(k)) << -u.x(), -u.y(), -1.0;
      res[static_cast<Eigen::Index>(k)] = len - r;
    }
    const Eigen::Vector3d step = j.colPivHouseholderQr().solve(-res);
    c += step.head<2>();
    r += step[2];
    fit.iterations = it + 1;
    if (step.norm() <= 1e-14 * scale) {
      fit.converged = true;
      break;
    }
  }
  r = std::abs(r);
  fit.center = pca.centroid + c.x() * ex + c.y() * ey;
  fit.normal = pca.axes.col(2);
  fit.radius = r;
  const Vec2 s = xy[0] - c;
  fit.start = s.norm() > 0.0 ? Vec3((s.x() * ex + s.y() * ey).normalized()) : ex;
  double sum = 0.0;
  for (size_t k = 0; k < m; ++k) {
    const double h = (points[k] - pca.centroid).dot(fit.normal);
    const double e = std::hypot((xy[k] - c).norm() - r, h);
    sum += e * e;
    fit.max_error = std::max(fit.max_error, e);
  }
  fit.rms_error = std::sqrt(sum / static_cast<double>(m));
  return fit;
}

}  // namespace anthesis::core
