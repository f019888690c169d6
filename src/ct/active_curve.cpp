#include "ct/active_curve.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/graph.h"

namespace anthesis::ct {
namespace {

std::string describe(const Vec3& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.1f, %.1f, %.1f)", p.x(), p.y(), p.z());
  return buf;
}

/// The V_f voxel nearest `p` within 3 voxels (of those the section allows), or -1.
int64_t snap(const Metric& m, const Vec3& p, const Section* section) {
  const Preprocessed& pre = m.pre();
  if (!p.allFinite()) return -1;
  int64_t best = -1;
  double best_d = 1e30;
  const auto& d = pre.grid.dims;
  for (int dz = -3; dz <= 3; ++dz)
    for (int dy = -3; dy <= 3; ++dy)
      for (int dx = -3; dx <= 3; ++dx) {
        const Vec3 q(std::round(p.x()) + dx, std::round(p.y()) + dy, std::round(p.z()) + dz);
        if (q.x() < 0 || q.y() < 0 || q.z() < 0 || q.x() >= d[0] || q.y() >= d[1] || q.z() >= d[2]) continue;
        const int64_t v = m.voxel_of(q);
        if (!pre.in_foreground(v) || (section && section->distance(q) >= section->band)) continue;
        const double dist = (q - p).squaredNorm();
        if (dist < best_d) best_d = dist, best = v;
      }
  return best;
}

double step_cost(const Metric& m, int64_t a, int64_t b, const Vec3& d, bool sqrt_cost) {
  const double c = 0.5 * (m.quadratic(a, d) + m.quadratic(b, d));  // Eq. 11: the mean of the two ends' metrics
  return sqrt_cost ? std::sqrt(std::max(c, 0.0)) : std::abs(c);
}

}  // namespace

Section plane_section(const Vec3& point, const Vec3& normal) {
  const Vec3 n = normal.normalized();
  Section s;
  s.distance = [point, n](const Vec3& q) { return std::abs((q - point).dot(n)); };
  s.project = [point, n](const Vec3& q) { return Vec3(q - (q - point).dot(n) * n); };
  return s;
}

Section ellipsoid_section(const Vec3& centre, const std::array<Vec3, 3>& axes, const Vec3& radii) {
  Mat3 a;
  for (int k = 0; k < 3; ++k) a.row(k) = axes[static_cast<size_t>(k)].normalized().transpose() / radii[k];
  Section s;
  s.distance = [a, centre](const Vec3& q) {
    const Vec3 u = a * (q - centre);
    const double f = u.norm();
    if (f < 1e-12) return 1e30;
    return std::abs(f - 1.0) / std::max((a.transpose() * u / f).norm(), 1e-12);
  };
  s.project = [a, centre](const Vec3& q) {
    const double f = (a * (q - centre)).norm();
    return f < 1e-12 ? q : Vec3(centre + (q - centre) / f);
  };
  return s;
}

std::vector<Vec3> shortest_voxel_path(const Metric& m, const Vec3& from, const Vec3& to, const CurveOptions& opt,
                                      const Section* section) {
  const Preprocessed& pre = m.pre();
  const int64_t a = snap(m, from, section), b = snap(m, to, section);
  if (a < 0) throw InputError("control point " + describe(from) + " is not within 3 voxels of the foreground" + (section ? " on its section" : ""));
  if (b < 0) throw InputError("control point " + describe(to) + " is not within 3 voxels of the foreground" + (section ? " on its section" : ""));
  if (a == b) return {pre.centre(a)};
  // The search box: the two points' box grown by the margin, clamped into the volume.
  const Vec3 pa = pre.centre(a), pb = pre.centre(b);
  const auto& d = pre.grid.dims;
  std::array<int64_t, 3> lo{}, hi{}, n{};
  for (int k = 0; k < 3; ++k) {
    lo[static_cast<size_t>(k)] = std::max<int64_t>(0, static_cast<int64_t>(std::floor(std::min(pa[k], pb[k]) - opt.search_margin)));
    hi[static_cast<size_t>(k)] = std::min<int64_t>(d[static_cast<size_t>(k)] - 1, static_cast<int64_t>(std::ceil(std::max(pa[k], pb[k]) + opt.search_margin)));
    n[static_cast<size_t>(k)] = hi[static_cast<size_t>(k)] - lo[static_cast<size_t>(k)] + 1;
  }
  const int64_t count = n[0] * n[1] * n[2];
  if (count > INT32_MAX) throw InputError("the search box between two control points is too large");
  auto local = [&](int64_t v) {
    const int64_t i = v % d[0] - lo[0], j = (v / d[0]) % d[1] - lo[1], k = v / (d[0] * d[1]) - lo[2];
    return static_cast<int>(i + n[0] * (j + n[1] * k));
  };
  auto global = [&](int l) {
    const int64_t i = l % n[0] + lo[0], j = (l / n[0]) % n[1] + lo[1], k = l / (n[0] * n[1]) + lo[2];
    return i + d[0] * (j + d[1] * k);
  };
  core::DijkstraOptions dopt;
  dopt.targets = {local(b)};
  const auto neighbours = [&](bool bridge) {
    return [&, bridge](int v, auto&& emit) {
      const int64_t g = global(v);
      const int64_t i = g % d[0], j = (g / d[0]) % d[1], k = g / (d[0] * d[1]);
      for (const auto& o : neighbour_offsets()) {
        const int64_t x = i + o[0], y = j + o[1], z = k + o[2];
        if (x < lo[0] || y < lo[1] || z < lo[2] || x > hi[0] || y > hi[1] || z > hi[2]) continue;
        const int64_t w = x + d[0] * (y + d[1] * z);
        const Vec3 q(static_cast<double>(x), static_cast<double>(y), static_cast<double>(z));
        if (section && section->distance(q) >= section->band) continue;
        const Vec3 step(o[0], o[1], o[2]);
        if (pre.in_foreground(w) && pre.in_foreground(g))
          emit(local(w), step_cost(m, g, w, step, opt.sqrt_cost));
        else if (bridge)
          emit(local(w), opt.gap_cost * step.norm());
      }
    };
  };
  // In the identity metric a step's cost is at least its L1 length (literal: |s|^2 = |s|_1 for
  // a step of the 26-neighbourhood) or its length (square root), and so is a gap's at any
  // gap_cost >= 1: a consistent bound of the cost still to go, and A* finds the same length of
  // path as Dijkstra while settling the voxels near the chord only (the initial surface's
  // vertical paths are most of a petal's searches).
  const Vec3 goal = pre.centre(b);
  const bool guided = m.kind() == MetricKind::Identity && (opt.gap_cost <= 0.0 || opt.gap_cost >= 1.0);
  const auto remaining = [&](int l) {
    const Vec3 delta = pre.centre(global(l)) - goal;
    return opt.sqrt_cost ? delta.norm() : delta.lpNorm<1>();
  };
  auto search = [&](bool bridge) {
    if (guided) return core::astar_implicit(static_cast<int>(count), local(a), local(b), neighbours(bridge), remaining);
    return core::dijkstra_implicit(static_cast<int>(count), {local(a)}, neighbours(bridge), dopt);
  };
  std::vector<int> path = search(false).path_to(local(b));
  if (path.empty() && opt.gap_cost > 0) path = search(true).path_to(local(b));
  if (path.empty())
    throw InputError("no path through the foreground joins " + describe(from) + " and " + describe(to) +
                     " (within " + std::to_string(static_cast<int>(opt.search_margin)) + " voxels of them)");
  std::vector<Vec3> out;
  out.reserve(path.size());
  for (const int l : path) out.push_back(pre.centre(global(l)));
  return out;
}

double path_cost(const Metric& m, const std::vector<Vec3>& path, bool sqrt_cost) {
  double c = 0.0;
  for (size_t i = 0; i + 1 < path.size(); ++i)
    c += step_cost(m, m.voxel_of(path[i]), m.voxel_of(path[i + 1]), path[i + 1] - path[i], sqrt_cost);
  return c;
}

std::vector<Vec3> resample(const std::vector<Vec3>& poly, double h) {
  if (poly.size() < 2) return poly;
  std::vector<double> s(poly.size(), 0.0);
  for (size_t i = 1; i < poly.size(); ++i) s[i] = s[i - 1] + (poly[i] - poly[i - 1]).norm();
  const double length = s.back();
  const int segments = std::max(1, static_cast<int>(std::lround(length / h)));
  std::vector<Vec3> out;
  out.reserve(static_cast<size_t>(segments) + 1);
  size_t j = 0;
  for (int k = 0; k <= segments; ++k) {
    const double t = length * k / segments;
    while (j + 2 < poly.size() && s[j + 1] < t) ++j;
    const double span = s[j + 1] - s[j];
    const double f = span > 0.0 ? std::clamp((t - s[j]) / span, 0.0, 1.0) : 0.0;
    out.push_back(poly[j] + f * (poly[j + 1] - poly[j]));
  }
  out.front() = poly.front();
  out.back() = poly.back();
  return out;
}

namespace {

/// L_c of Eq. 10 at every vertex, zero at the two ends.
std::vector<Vec3> laplacians(const std::vector<Vec3>& p, double h) {
  std::vector<Vec3> l(p.size(), Vec3::Zero());
  for (size_t i = 1; i + 1 < p.size(); ++i) l[i] = (p[i + 1] - 2.0 * p[i] + p[i - 1]) / (h * h);
  return l;
}

/// The metric term of the segment from a to b (Eq. 10's second sum, one term).
double segment_term(const Metric& m, const Vec3& a, const Vec3& b, double h) {
  const Vec3 t = (b - a) / h;
  return std::abs(0.5 * (m.quadratic(m.voxel_of(a), t) + m.quadratic(m.voxel_of(b), t)));
}

}  // namespace

double curve_energy(const Metric& m, const std::vector<Vec3>& p, double h, double alpha) {
  double e = 0.0;
  const std::vector<Vec3> l = laplacians(p, h);
  for (size_t i = 1; i + 1 < p.size(); ++i) e += 0.5 * l[i].squaredNorm();
  for (size_t i = 0; i + 1 < p.size(); ++i) e += alpha * segment_term(m, p[i], p[i + 1], h);
  return e;
}

CurveFit fit_curve(const Metric& m, const std::vector<Vec3>& control, const CurveOptions& opt, const Section* section) {
  if (control.size() < 2) throw InputError("an active curve needs at least 2 control points, got " + std::to_string(control.size()));
  if (!(opt.h >= 1.0 && opt.h <= 100.0)) throw InputError("the curve's h must be in [1, 100] voxels");
  if (opt.max_iterations < 0 || opt.max_iterations > 100000) throw InputError("the curve's iterations must be 0-100000");
  const Preprocessed& pre = m.pre();
  for (const Vec3& q : control)
    if (!pre.inside(q)) throw InputError("control point " + describe(q) + " is outside the volume");
  const double h = opt.h;
  const double alpha = opt.alpha >= 0.0 ? opt.alpha : 0.01 / (h * h);
  const double eps = opt.epsilon >= 0.0 ? opt.epsilon : 0.005 * h * h * h * h;
  CurveFit fit;
  // Each piece between successive control points is resampled on its own, so every control
  // point is a vertex of the curve and stays fixed (the curve network meets there).
  for (size_t c = 0; c + 1 < control.size(); ++c) {
    std::vector<Vec3> piece = shortest_voxel_path(m, control[c], control[c + 1], opt, section);
    if (piece.size() < 2) piece.push_back(piece.back());
    const std::vector<Vec3> r = resample(piece, h);
    if (fit.initial.empty()) {
      fit.fixed.push_back(0);
      fit.initial.push_back(r.front());
    }
    fit.initial.insert(fit.initial.end(), r.begin() + 1, r.end());
    fit.fixed.push_back(static_cast<int>(fit.initial.size()) - 1);
  }
  std::vector<char> is_fixed(fit.initial.size(), 0);
  for (const int f : fit.fixed) is_fixed[static_cast<size_t>(f)] = 1;
  std::vector<Vec3> p = fit.initial;
  fit.initial_energy = curve_energy(m, p, h, alpha);
  const size_t n = p.size();
  for (int it = 0; it < opt.max_iterations && n > 2; ++it) {
    const std::vector<Vec3> l = laplacians(p, h);
    std::vector<Vec3> next = p;
    double moved = 0.0;
    int free = 0;
    for (size_t i = 1; i + 1 < n; ++i) {
      if (is_fixed[i]) continue;
      // Smoothness: L_c(L_c(p_i)), with L_c = 0 at the two ends (Eq. 12's closed form).
      const Vec3 g1 = (l[i + 1] - 2.0 * l[i] + l[i - 1]) / (h * h);
      // Metric length: central differences of the two segments' terms, a voxel either way.
      Vec3 g2;
      for (int a = 0; a < 3; ++a) {
        Vec3 plus = p[i], minus = p[i];
        plus[a] += 1.0;
        minus[a] -= 1.0;
        const double ep = segment_term(m, p[i - 1], plus, h) + segment_term(m, plus, p[i + 1], h);
        const double em = segment_term(m, p[i - 1], minus, h) + segment_term(m, minus, p[i + 1], h);
        g2[a] = alpha * (ep - em) / 2.0;
      }
      Vec3 q = p[i] - eps * (g1 + g2);
      if (section) q = section->project(q);
      // A vertex that would leave V_f goes back to where it was.
      if (!pre.inside(q) || !pre.in_foreground(m.voxel_of(q))) q = p[i];
      moved += (q - p[i]).norm();
      ++free;
      next[i] = q;
    }
    p = std::move(next);
    fit.iterations = it + 1;
    if (free == 0 || moved / free < opt.tolerance) {
      fit.converged = true;
      break;
    }
  }
  if (n <= 2) fit.converged = true;
  fit.points = std::move(p);
  fit.energy = curve_energy(m, fit.points, h, alpha);
  return fit;
}

}  // namespace anthesis::ct
