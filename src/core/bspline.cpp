#include "core/bspline.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "core/error.h"

namespace anthesis::core {

namespace {

/// Knot vector for `n` control points (already expanded when periodic) of degree p.
std::vector<double> make_knots(int n, int p, KnotType type) {
  std::vector<double> k(n + p + 1);
  if (type == KnotType::Clamped) {
    const int interior = n - p - 1;
    for (int i = 0; i <= p; ++i) {
      k[i] = 0.0;
      k[n + i] = 1.0;
    }
    for (int i = 1; i <= interior; ++i) k[p + i] = static_cast<double>(i) / (interior + 1);
  } else {
    for (int i = 0; i < n + p + 1; ++i) k[i] = static_cast<double>(i);
  }
  return k;
}

int find_span(const std::vector<double>& knots, int n, int p, double u) {
  // Valid spans are p .. n-1 (Piegl & Tiller A2.1).
  if (u >= knots[n]) return n - 1;
  if (u <= knots[p]) return p;
  int lo = p, hi = n;
  int mid = (lo + hi) / 2;
  while (u < knots[mid] || u >= knots[mid + 1]) {
    if (u < knots[mid])
      hi = mid;
    else
      lo = mid;
    mid = (lo + hi) / 2;
  }
  return mid;
}

/// Basis functions and their derivatives up to `nd` (at most 2) at u (Piegl & Tiller A2.3),
/// in arrays on the stack: degrees go up to 7, and curves are sampled point by point.
constexpr int kMaxDegree = 7;
using BasisRow = std::array<double, kMaxDegree + 1>;
std::array<BasisRow, 3> basis_derivs(const std::vector<double>& U, int span, int p, double u, int nd) {
  std::array<BasisRow, kMaxDegree + 1> ndu{};
  BasisRow left{}, right{};
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[j] = u - U[span + 1 - j];
    right[j] = U[span + j] - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      const double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  std::array<BasisRow, 3> ders{};
  for (int j = 0; j <= p; ++j) ders[0][j] = ndu[j][p];
  std::array<BasisRow, 2> a{};
  for (int r = 0; r <= p; ++r) {
    int s1 = 0, s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= nd; ++k) {
      double d = 0.0;
      const int rk = r - k, pk = p - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        d += a[s2][k] * ndu[r][pk];
      }
      ders[k][r] = d;
      std::swap(s1, s2);
    }
  }
  int r = p;
  for (int k = 1; k <= nd; ++k) {
    for (int j = 0; j <= p; ++j) ders[k][j] *= r;
    r *= (p - k);
  }
  return ders;
}

void check_control(const std::vector<Vec3>& control, const char* what) {
  for (size_t i = 0; i < control.size(); ++i)
    if (!control[i].allFinite())
      throw InputError(std::string(what) + ": control point " + std::to_string(i) + " is not finite");
}

int min_points(KnotType type, int degree) { return type == KnotType::Closed ? degree : degree + 1; }

}  // namespace

BSplineBasis bspline_basis(const std::vector<double>& knots, int degree, double u, int order) {
  const int n = static_cast<int>(knots.size()) - degree - 1;
  if (degree < 1 || degree > kMaxDegree) throw InputError("bspline basis: degree = " + std::to_string(degree) + " is outside [1, 7]");
  if (n < degree + 1) throw InputError("bspline basis: " + std::to_string(knots.size()) + " knots are too few for degree " + std::to_string(degree));
  const int nd = std::clamp(order, 0, 2);
  u = std::clamp(u, knots[degree], knots[n]);
  BSplineBasis b;
  b.span = find_span(knots, n, degree, u);
  const auto d = basis_derivs(knots, b.span, degree, u, nd);
  for (int k = 0; k <= nd; ++k)
    for (int j = 0; j <= degree; ++j) b.values[k][j] = d[k][j];
  return b;
}

BSplineCurve::BSplineCurve(std::vector<Vec3> control, KnotType type, int degree)
    : type_(type), degree_(degree) {
  if (degree < 1 || degree > kMaxDegree) throw InputError("bspline: degree = " + std::to_string(degree) + " is outside [1, 7]");
  if (static_cast<int>(control.size()) < min_points(type, degree))
    throw InputError("bspline: " + std::to_string(control.size()) + " control points are too few for degree " +
                     std::to_string(degree));
  check_control(control, "bspline");
  if (type == KnotType::Closed)
    for (int i = 0; i < degree; ++i) control.push_back(control[i]);
  control_ = std::move(control);
  const int n = static_cast<int>(control_.size());
  knots_ = make_knots(n, degree, type);
  u0_ = knots_[degree];
  u1_ = knots_[n];
}

std::vector<Vec3> BSplineCurve::evaluate_all(double t, int max_order) const {
  const int n = static_cast<int>(control_.size());
  const double u = u0_ + std::clamp(t, 0.0, 1.0) * (u1_ - u0_);
  const int span = find_span(knots_, n, degree_, u);
  const auto d = basis_derivs(knots_, span, degree_, u, max_order);
  std::vector<Vec3> out(max_order + 1, Vec3::Zero());
  double scale = 1.0;
  for (int k = 0; k <= max_order; ++k) {
    for (int j = 0; j <= degree_; ++j) out[k] += d[k][j] * control_[span - degree_ + j];
    out[k] *= scale;  // chain rule for t -> u
    scale *= (u1_ - u0_);
  }
  return out;
}

Vec3 BSplineCurve::evaluate(double t) const {
  const int n = static_cast<int>(control_.size());
  const double u = u0_ + std::clamp(t, 0.0, 1.0) * (u1_ - u0_);
  const int span = find_span(knots_, n, degree_, u);
  const auto d = basis_derivs(knots_, span, degree_, u, 0);
  Vec3 out = Vec3::Zero();
  for (int j = 0; j <= degree_; ++j) out += d[0][j] * control_[span - degree_ + j];
  return out;
}

Vec3 BSplineCurve::derivative(double t, int order) const {
  if (order < 1 || order > 2) throw InputError("bspline: derivative order = " + std::to_string(order) + " is outside [1, 2]");
  return evaluate_all(t, std::min(order, degree_))[std::min(order, degree_)] * (order > degree_ ? 0.0 : 1.0);
}

std::vector<Vec3> BSplineCurve::sample(int count) const {
  if (count < 2) throw InputError("bspline: sample count = " + std::to_string(count) + " is below 2");
  std::vector<Vec3> pts;
  pts.reserve(count);
  const int denom = type_ == KnotType::Closed ? count : count - 1;
  for (int i = 0; i < count; ++i) pts.push_back(evaluate(static_cast<double>(i) / denom));
  return pts;
}

Polyline BSplineCurve::polyline(int count) const {
  Polyline p;
  p.points = sample(count);
  p.closed = type_ == KnotType::Closed;
  return p;
}

BSplineSurface::BSplineSurface(std::vector<Vec3> control, int nu, int nv, KnotType type_u, KnotType type_v,
                               int degree_u, int degree_v)
    : nu_(nu), nv_(nv) {
  if (nu < 1 || nv < 1 || static_cast<int>(control.size()) != nu * nv)
    throw InputError("bspline surface: control net has " + std::to_string(control.size()) + " points, expected " +
                     std::to_string(nu) + " x " + std::to_string(nv));
  for (const int d : {degree_u, degree_v})
    if (d < 1 || d > kMaxDegree) throw InputError("bspline surface: degree = " + std::to_string(d) + " is outside [1, 7]");
  if (nu < min_points(type_u, degree_u) || nv < min_points(type_v, degree_v))
    throw InputError("bspline surface: control net " + std::to_string(nu) + " x " + std::to_string(nv) +
                     " is too small for its degrees");
  check_control(control, "bspline surface");
  const int eu = type_u == KnotType::Closed ? nu + degree_u : nu;
  const int ev = type_v == KnotType::Closed ? nv + degree_v : nv;
  control_.resize(static_cast<size_t>(eu) * ev);
  for (int i = 0; i < eu; ++i)
    for (int j = 0; j < ev; ++j) control_[static_cast<size_t>(i) * ev + j] = control[(i % nu) * nv + (j % nv)];
  du_ = {make_knots(eu, degree_u, type_u), degree_u, eu, type_u, 0, 0};
  dv_ = {make_knots(ev, degree_v, type_v), degree_v, ev, type_v, 0, 0};
  du_.u0 = du_.knots[degree_u];
  du_.u1 = du_.knots[eu];
  dv_.u0 = dv_.knots[degree_v];
  dv_.u1 = dv_.knots[ev];
}

BSplineSurface::Basis BSplineSurface::basis(const Dir& d, double t) const {
  const double u = d.u0 + std::clamp(t, 0.0, 1.0) * (d.u1 - d.u0);
  Basis b;
  b.span = find_span(d.knots, d.count, d.degree, u);
  auto ders = basis_derivs(d.knots, b.span, d.degree, u, 1);
  b.n[0].assign(ders[0].begin(), ders[0].begin() + d.degree + 1);
  b.n[1].assign(ders[1].begin(), ders[1].begin() + d.degree + 1);
  for (double& x : b.n[1]) x *= (d.u1 - d.u0);
  return b;
}

Vec3 BSplineSurface::combine(const Basis& bu, int ou, const Basis& bv, int ov) const {
  Vec3 p = Vec3::Zero();
  const int ev = dv_.count;
  for (int i = 0; i <= du_.degree; ++i) {
    const int ci = bu.span - du_.degree + i;
    for (int j = 0; j <= dv_.degree; ++j) {
      const int cj = bv.span - dv_.degree + j;
      p += bu.n[ou][i] * bv.n[ov][j] * control_[static_cast<size_t>(ci) * ev + cj];
    }
  }
  return p;
}

Vec3 BSplineSurface::evaluate(double u, double v) const { return combine(basis(du_, u), 0, basis(dv_, v), 0); }
Vec3 BSplineSurface::derivative_u(double u, double v) const { return combine(basis(du_, u), 1, basis(dv_, v), 0); }
Vec3 BSplineSurface::derivative_v(double u, double v) const { return combine(basis(du_, u), 0, basis(dv_, v), 1); }

Vec3 BSplineSurface::normal(double u, double v) const {
  Vec3 n = derivative_u(u, v).cross(derivative_v(u, v));
  if (n.norm() < 1e-14) {  // singular point (a pole or collapsed edge): step inwards
    const double eu = u < 0.5 ? 1e-4 : -1e-4, ev = v < 0.5 ? 1e-4 : -1e-4;
    n = derivative_u(u + eu, v + ev).cross(derivative_v(u + eu, v + ev));
  }
  const double len = n.norm();
  return len > 0.0 ? Vec3(n / len) : Vec3::UnitY();
}

TriangleMesh BSplineSurface::tessellate(int su, int sv) const {
  if (su < 2 || sv < 2) throw InputError("bspline surface: tessellation needs at least 2 x 2 samples");
  const bool cu = du_.type == KnotType::Closed, cv = dv_.type == KnotType::Closed;
  TriangleMesh m;
  for (int i = 0; i < su; ++i) {
    const double u = static_cast<double>(i) / (cu ? su : su - 1);
    for (int j = 0; j < sv; ++j) {
      const double v = static_cast<double>(j) / (cv ? sv : sv - 1);
      m.positions.push_back(evaluate(u, v));
      m.normals.push_back(normal(u, v));
      m.uvs.emplace_back(u, v);
    }
  }
  const int iu = cu ? su : su - 1, iv = cv ? sv : sv - 1;
  for (int i = 0; i < iu; ++i)
    for (int j = 0; j < iv; ++j) {
      const int a = i * sv + j, b = ((i + 1) % su) * sv + j;
      const int c = ((i + 1) % su) * sv + (j + 1) % sv, d = i * sv + (j + 1) % sv;
      m.add_triangle(a, b, c);
      m.add_triangle(a, c, d);
    }
  return m;
}

}  // namespace anthesis::core
