#include "procedural/texture.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/mesh_edges.h"

namespace anthesis::procedural {

using core::smoothstep;

using core::Vec2;
using core::Vec3;

namespace {

/// Dijkstra on the mesh edges from `source`; returns the predecessor of every vertex.
std::vector<int> shortest_paths(const FlatSheet& s, int source) {
  return core::shortest_edge_paths(s.triangles, s.points.size(), {source}, [&](int a, int b) { return (s.points[a] - s.points[b]).norm(); })
      .previous;
}

/// Smooth value noise in [-1, 1] on a periodic grid of `cells`.
class ValueNoise {
 public:
  ValueNoise(core::Random& rng, int cells) : n_(cells), v_(static_cast<size_t>(cells) * cells) {
    for (double& x : v_) x = rng.uniform(-1.0, 1.0);
  }
  double operator()(double u, double v) const {
    const double x = u * n_, y = v * n_;
    const int x0 = core::floor_int(x), y0 = core::floor_int(y);
    const double fx = x - x0, fy = y - y0;
    // The lattice wraps around: cells in [0, n) (the usual case) need no division.
    auto wrap = [&](int i) { return i >= 0 && i < n_ ? i : ((i % n_) + n_) % n_; };
    const int i0 = wrap(x0), j0 = wrap(y0);
    const int i1 = i0 + 1 == n_ ? 0 : i0 + 1, j1 = j0 + 1 == n_ ? 0 : j0 + 1;
    auto at = [&](int i, int j) { return v_[static_cast<size_t>(j) * n_ + i]; };
    const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
    const double a = at(i0, j0) + sx * (at(i1, j0) - at(i0, j0));
    const double b = at(i0, j1) + sx * (at(i1, j1) - at(i0, j1));
    return a + sy * (b - a);
  }

 private:
  int n_;
  std::vector<double> v_;
};

/// Indices of the points of `p` that Douglas-Peucker keeps at tolerance `tol` (ends always).
std::vector<size_t> simplify_path(const std::vector<Vec2>& p, double tol) {
  std::vector<char> keep(p.size(), 0);
  if (p.empty()) return {};
  keep.front() = keep.back() = 1;
  std::vector<std::pair<size_t, size_t>> todo = {{0, p.size() - 1}};
  while (!todo.empty()) {
    const auto [a, b] = todo.back();
    todo.pop_back();
    const Vec2 ab = p[b] - p[a];
    const double len = std::max(ab.norm(), 1e-300);
    double worst = -1.0;
    size_t at = a;
    for (size_t i = a + 1; i < b; ++i) {
      const Vec2 q = p[i] - p[a];
      const double d = std::abs(ab.x() * q.y() - ab.y() * q.x()) / len;
      if (d > worst) worst = d, at = i;
    }
    if (worst > tol) {
      keep[at] = 1;
      todo.emplace_back(a, at);
      todo.emplace_back(at, b);
    }
  }
  std::vector<size_t> out;
  for (size_t i = 0; i < p.size(); ++i)
    if (keep[i]) out.push_back(i);
  return out;
}

/// exp(-x / 2) for x in [0, kRange) by a table with linear interpolation (error below 2e-5).
class GaussTable {
 public:
  static constexpr double kRange = 6.25;  // (2.5 sigma)^2
  static constexpr int kSize = 256;
  GaussTable() {
    for (int i = 0; i <= kSize; ++i) v_[i] = std::exp(-0.5 * kRange * i / kSize);
  }
  const double* data() const { return v_.data(); }

 private:
  std::array<double, kSize + 1> v_{};
};

/// What one row of one streak segment needs, every term linear in the texel's x.
struct StreakRow {
  double ax, qy_ay;            // a.x and the row's height over a
  double abx, aby, inv_ab2;    // the segment a -> b
  double own_a0, own_ax;       // texel drawn when own_a0 + own_ax qx >= 0 (the joint at a)
  double own_b0, own_bx;       // and own_b0 + own_bx qx < 0 (the joint at b)
  double t0, dt;               // the profile at the nearest point f: t0 + f dt
  double inv_s2;
};

// Texels lo..hi of a row: each takes, where the segment owns it and is within reach, the
// profile times the Gaussian of its distance, if that is stronger than what the row holds.
// Built for AVX2 and for the baseline (target_clones), four texels a step where the
// processor allows; texture.cpp is compiled without contraction, so both give the same bits.
__attribute__((target_clones("arch=x86-64-v3", "default")))
void draw_streak_row(double* __restrict row, int lo, int hi, const StreakRow& r, const double* __restrict gauss) {
  constexpr double kRange = GaussTable::kRange;
  constexpr int kSize = GaussTable::kSize;
  for (int x = lo; x <= hi; ++x) {
    const double qx = x + 0.5, px = qx - r.ax;
    const double own_a = r.own_a0 + r.own_ax * qx, own_b = r.own_b0 + r.own_bx * qx;
    const double f = std::min(std::max((px * r.abx + r.qy_ay * r.aby) * r.inv_ab2, 0.0), 1.0);
    const double dx = px - f * r.abx, dy = r.qy_ay - f * r.aby;
    const double d2 = (dx * dx + dy * dy) * r.inv_s2;
    const double gi = std::min(d2, kRange) * (kSize / kRange);
    const int i = std::min(static_cast<int>(gi), kSize - 1);
    const double g = gauss[i] + (gi - i) * (gauss[i + 1] - gauss[i]);
    const bool drawn = (own_a >= 0.0) & (own_b < 0.0) & (d2 < kRange);
    const double v = (r.t0 + f * r.dt) * g * (drawn ? 1.0 : 0.0);
    const double held = row[x];
    row[x] = std::abs(v) > std::abs(held) ? v : held;
  }
}


/// The sRGB bytes of a pigment at 2048 densities spread over [lo, hi], for textures whose
/// texels all take the pigment's colour as it is: a texel's colour is then one lookup. The
/// nearest of the densities is within (hi - lo) / 4094 of the texel's; for densities spread
/// over under 1 that moves a byte by under 0.1 except in channels near black, where sRGB is
/// steepest (up to 0.4 for a channel of 0.01, 0.8 for one of 0): there about 2% of texels are
/// one byte from the exact colour. NaN and densities outside the range take the exact colour.
class PigmentBytes {
 public:
  /// For the densities `taus`: the range runs from the least (NaN aside) to the greatest, at
  /// most 1 above it.
  PigmentBytes(const Pigment& pig, const std::vector<double>& taus) : pig_(pig) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const double t : taus) {
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    lo_ = lo;
    hi_ = std::min(hi, lo + 1.0);
    scale_ = hi_ > lo_ ? (kSize - 1) / (hi_ - lo_) : 0.0;
    core::Image row(kSize, 1);
    for (int i = 0; i < kSize; ++i) row.set_linear(i, 0, pig(lo_ + (hi_ > lo_ ? (hi_ - lo_) * i / (kSize - 1) : 0.0)));
    bytes_ = std::move(row.rgba);
  }
  void put(core::Image& img, int x, int y, double tau) const {
    if (!(tau >= lo_ && tau <= hi_)) {
      img.set_linear(x, y, pig_(tau));
      return;
    }
    const uint8_t* b = &bytes_[static_cast<size_t>((tau - lo_) * scale_ + 0.5) * 4];
    std::copy(b, b + 4, img.pixel(x, y));
  }

 private:
  static constexpr int kSize = 2048;
  const Pigment& pig_;
  double lo_, hi_, scale_;
  std::vector<uint8_t> bytes_;
};

}  // namespace


Pigment::Pigment(const Vec3& color) : c_(color.cwiseMax(0.0).cwiseMin(1.0)) {
  for (int k = 0; k < 3; ++k) log_c_[k] = c_[k] > 0.0 ? std::log(c_[k]) : -std::numeric_limits<double>::infinity();
  // c^tau on [1, kTableEnd] at 1024 steps: linear interpolation is within 1e-5 of it there.
  deep_.resize(kTableSteps + 1);
  for (int i = 0; i <= kTableSteps; ++i) deep_[i] = exact_deep(1.0 + (kTableEnd - 1.0) * i / kTableSteps);
}

Vec3 Pigment::exact_deep(double tau) const {
  return Vec3(std::exp(tau * log_c_[0]), std::exp(tau * log_c_[1]), std::exp(tau * log_c_[2]));
}

/// Streak paths: shortest paths on the mesh from the root to points spread along the outer
/// outline (the paper's backtracking search), smoothed so they do not zigzag along edges.
std::vector<std::vector<Vec2>> streak_paths(const FlatSheet& s, const PetalTextureParams& p, core::Random& rng) {
  const size_t n = s.points.size();
  const double L = s.length;
  const int root = s.vein.front();
  const std::vector<int> prev = shortest_paths(s, root);
  std::vector<std::pair<double, int>> ends;
  for (size_t i = 0; i < n; ++i)
    if (s.on_boundary[i] && s.points[i].x() > 0.35 * L) ends.emplace_back(std::atan2(s.points[i].y(), s.points[i].x()), static_cast<int>(i));
  std::sort(ends.begin(), ends.end());
  std::vector<std::vector<Vec2>> paths;
  if (ends.empty()) return paths;
  for (int k = 0; k < p.streak_num; ++k) {
    const double f = (k + 0.5 + rng.jitter(0.3)) / p.streak_num;
    const int end = ends[std::min(ends.size() - 1, static_cast<size_t>(std::clamp(f, 0.0, 0.999) * ends.size()))].second;
    std::vector<Vec2> path;
    for (int v = end; v >= 0; v = prev[v]) path.push_back(s.points[v]);
    std::reverse(path.begin(), path.end());
    for (int it = 0; it < 6; ++it)  // Laplacian smoothing with fixed ends
      for (size_t j = 1; j + 1 < path.size(); ++j) path[j] = 0.5 * path[j] + 0.25 * (path[j - 1] + path[j + 1]);
    paths.push_back(std::move(path));
  }
  return paths;
}

std::vector<double> petal_density(const FlatSheet& s, const PetalTextureParams& p, core::Random& rng) {
  const size_t n = s.points.size();
  const double L = s.length, W = s.width, half = 0.5 * W;
  std::vector<int> boundary;
  for (size_t i = 0; i < n; ++i)
    if (s.on_boundary[i]) boundary.push_back(static_cast<int>(i));
  std::vector<double> density(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec2& q = s.points[i];
    double db = std::numeric_limits<double>::infinity();
    for (int b : boundary)
      if (s.points[b].x() > 0.02 * L) db = std::min(db, (q - s.points[b]).norm());
    double tau = 1.0;
    tau *= 1.0 + (p.contour_weight - 1.0) * (1.0 - smoothstep(0.0, std::max(1e-9, p.contour_width * half), db));
    tau *= 1.0 + (p.root_weight - 1.0) * (1.0 - smoothstep(0.5 * p.root_width * L, std::max(1e-9, p.root_width * L), q.x()));
    for (int c = 0; c < p.curve_num; ++c) {
      const double at = (c + 1.0) / (p.curve_num + 1.0) * L + 0.04 * L * std::sin(6.0 * q.y() / W + c);
      const double e = (q.x() - at) / (0.03 * L);
      tau *= 1.0 + (p.curve_weight - 1.0) * std::exp(-e * e);
    }
    tau *= 1.0 + rng.jitter(p.weight_random);
    density[i] = tau;
  }
  return density;
}

namespace {

/// Sheet coordinates (x along the chord, y across) to texel coordinates of an N x N texture:
/// the base at the bottom row, the tip at the top.
struct TexelMap {
  double length, width;
  int n;
  Vec2 operator()(const Vec2& q) const { return Vec2((q.y() / width + 0.5) * n, (1.0 - q.x() / length) * n); }
};

/// The density tau, smooth over the sheet's triangles, rasterised into `dens` (N x N); texels
/// outside the sheet keep what they hold.
void rasterise_density(const FlatSheet& s, const std::vector<double>& tau, const TexelMap& to_px, std::vector<double>& dens) {
  const int N = to_px.n;
  std::vector<Vec2> uv(s.points.size());
  for (size_t i = 0; i < s.points.size(); ++i) uv[i] = to_px(s.points[i]);
  for (const auto& t : s.triangles) {
    const Vec2 &a = uv[t[0]], &b = uv[t[1]], &c = uv[t[2]];
    const int x0 = std::max(0, core::floor_int(std::min({a.x(), b.x(), c.x()})));
    const int x1 = std::min(N - 1, core::ceil_int(std::max({a.x(), b.x(), c.x()})));
    const int y0 = std::max(0, core::floor_int(std::min({a.y(), b.y(), c.y()})));
    const int y1 = std::min(N - 1, core::ceil_int(std::max({a.y(), b.y(), c.y()})));
    const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (std::abs(area) < 1e-12) continue;
    const double inv = 1.0 / area;
    const double eps = -0.5 / N;  // a thin overlap closes cracks between triangles
    // Each barycentric weight is linear along a row, w = c0 + c1 * qx, so the texels of a row
    // where all three are at least eps form one run, found from the three bounds; along it
    // the density is linear too.
    const double d1 = (c - a).y() * inv, d2 = -(b - a).y() * inv;
    const std::array<double, 3> slope{-d1 - d2, d1, d2};
    std::array<double, 3> inv_slope{};
    for (int k = 0; k < 3; ++k) inv_slope[k] = slope[k] != 0.0 ? 1.0 / slope[k] : 0.0;
    const double t0 = tau[t[0]], dt1 = tau[t[1]] - t0, dt2 = tau[t[2]] - t0;
    for (int y = y0; y <= y1; ++y) {
      const double qy = y + 0.5;
      const double e1 = (-a.x() * (c - a).y() - (qy - a.y()) * (c - a).x()) * inv;
      const double e2 = ((b - a).x() * (qy - a.y()) + a.x() * (b - a).y()) * inv;
      const std::array<double, 3> at0{1.0 - e1 - e2, e1, e2};  // the weights at qx = 0
      double lo = x0 + 0.5, hi = x1 + 0.5;
      for (int k = 0; k < 3; ++k) {
        if (slope[k] > 0.0) lo = std::max(lo, (eps - at0[k]) * inv_slope[k]);
        else if (slope[k] < 0.0) hi = std::min(hi, (eps - at0[k]) * inv_slope[k]);
        else if (at0[k] < eps) hi = lo - 1.0;
      }
      if (!(hi >= lo)) continue;
      const int xa = std::max(x0, core::ceil_int(lo - 0.5)), xb = std::min(x1, core::floor_int(hi - 0.5));
      double* row = &dens[static_cast<size_t>(y) * N];
      for (int x = xa; x <= xb; ++x) {
        const double qx = x + 0.5;
        row[x] = t0 + (e1 + d1 * qx) * dt1 + (e2 + d2 * qx) * dt2;
      }
    }
  }
}

// Keeps the texels of row qy with (q - p0) . m >= 0, a texel wider for rounding; false if
// none. The exact test is made texel by texel.
bool ahead(const Vec2& p0, const Vec2& m, double qy, int& lo, int& hi) {
  const double along = (qy - p0.y()) * m.y();
  if (std::abs(m.x()) > 1e-12) {
    const double edge = std::clamp(p0.x() - along / m.x() - 0.5, lo - 1.0, hi + 1.0);
    if (m.x() > 0.0) lo = std::max(lo, core::floor_int(edge));
    else hi = std::min(hi, core::ceil_int(edge));
    return lo <= hi;
  }
  return along >= 0.0;
}

/// One stretch of a streak (a segment of its simplified path, points i0 to i1) drawn into
/// `streak`.
struct StreakPath {
  const std::vector<Vec2>& path;  ///< sheet coordinates
  const std::vector<Vec2>& px;    ///< texel coordinates
  const std::vector<size_t>& kept;
  const std::vector<Vec2>& bisector;
  Vec2 ps;
  double span, reach, inv_s2;
};

void draw_segment(const StreakPath& sp, size_t j, const PetalTextureParams& p, int N, const double* gauss, std::vector<double>& streak) {
  const std::vector<Vec2>& path = sp.path;
  const std::vector<Vec2>& px = sp.px;
  const Vec2 ps = sp.ps;
  const double span = sp.span, reach = sp.reach, inv_s2 = sp.inv_s2;
  const size_t i0 = sp.kept[j - 1], i1 = sp.kept[j];
  const Vec2 a = px[i0], b = px[i1], ab = b - a;
  const Vec2 ma = sp.bisector[j - 1], mb = sp.bisector[j];
  const bool split_a = ma.x() != 0.0 || ma.y() != 0.0, split_b = mb.x() != 0.0 || mb.y() != 0.0;
  const double inv_ab2 = 1.0 / std::max(ab.squaredNorm(), 1e-300);
  const double ta = std::min(1.0, (path[i0] - ps).norm() / span), tb = std::min(1.0, (path[i1] - ps).norm() / span);
  const int x0 = std::max(0, core::floor_int(std::min(a.x(), b.x()) - reach));
  const int x1 = std::min(N - 1, core::ceil_int(std::max(a.x(), b.x()) + reach));
  const int y0 = std::max(0, core::floor_int(std::min(a.y(), b.y()) - reach));
  const int y1 = std::min(N - 1, core::ceil_int(std::max(a.y(), b.y()) + reach));
  for (int y = y0; y <= y1; ++y) {
    // Only texels within reach of the part of the segment within reach of the row.
    const double qy = y + 0.5;
    double t0 = 0.0, t1 = 1.0;
    if (std::abs(ab.y()) > 1e-12) {
      const double s0 = (qy - reach - a.y()) / ab.y(), s1 = (qy + reach - a.y()) / ab.y();
      t0 = std::max(0.0, std::min(s0, s1));
      t1 = std::min(1.0, std::max(s0, s1));
      if (t0 > t1) continue;
    }
    const double xa = a.x() + t0 * ab.x(), xb = a.x() + t1 * ab.x();
    int lo = std::max(x0, core::floor_int(std::min(xa, xb) - reach) - 1);
    int hi = std::min(x1, core::ceil_int(std::max(xa, xb) + reach) + 1);
    if (lo > hi) continue;  // the segment's reach on this row is off the texture
    if (split_a && !ahead(a, ma, qy, lo, hi)) continue;
    if (split_b && !ahead(b, -mb, qy, lo, hi)) continue;
    StreakRow sr;
    sr.ax = a.x();
    sr.qy_ay = qy - a.y();
    sr.abx = ab.x();
    sr.aby = ab.y();
    sr.inv_ab2 = inv_ab2;
    // (q - a) . ma and (q - b) . mb as c0 + c1 qx; the segment after computes its own
    // (q - b) . mb the same way, so each texel goes to exactly one of the two.
    sr.own_a0 = split_a ? -a.x() * ma.x() + (qy - a.y()) * ma.y() : 1.0;
    sr.own_ax = split_a ? ma.x() : 0.0;
    sr.own_b0 = split_b ? -b.x() * mb.x() + (qy - b.y()) * mb.y() : -1.0;
    sr.own_bx = split_b ? mb.x() : 0.0;
    sr.t0 = p.max_weight + ta * (p.min_weight - p.max_weight) - 1.0;
    sr.dt = (tb - ta) * (p.min_weight - p.max_weight);
    sr.inv_s2 = inv_s2;
    draw_streak_row(&streak[static_cast<size_t>(y) * N], lo, hi, sr, gauss);
  }
}

/// The streaks (Eq. 6-7) drawn into `streak` (N x N, zero where there is none).
void draw_streaks(const FlatSheet& s, const PetalTextureParams& p, core::Random& rng, const TexelMap& to_px, std::vector<double>& streak) {
  const int N = to_px.n;
  // Streaks drawn along their paths (Eq. 6-7): the density goes from tau_s = MaxWeight at the
  // root to tau_e = MinWeight at the streak's end, by the distance from the root in the
  // sheet's plane over the root-to-end distance; across the streak it falls off smoothly.
  streak.assign(static_cast<size_t>(N) * N, 0.0);
  const GaussTable gauss;
  for (const auto& path : streak_paths(s, p, rng)) {
    const Vec2 ps = path.front(), pe = path.back();
    const double span = std::max((pe - ps).norm(), 1e-12);
    const double sigma = std::max(0.6, 0.5 * p.streak_width * N * rng.uniform(0.7, 1.3));
    const double reach = 2.5 * sigma, inv_s2 = 1.0 / (sigma * sigma);
    // Each texel near a segment takes the profile at its nearest point of the segment: the
    // limit of stamping Gaussians densely along the path, at one evaluation a texel a segment.
    // The smoothed path, as few segments as keep it within a fifth of a texel.
    std::vector<Vec2> px(path.size());
    for (size_t j = 0; j < path.size(); ++j) px[j] = to_px(path[j]);
    const std::vector<size_t> kept = simplify_path(px, 0.2);
    // Segments are short beside the streak's reach, so a texel is near several. At a joint
    // that bends by less than 90 degrees the bisector splits the texels between the two
    // segments: on the inner side each texel is nearer the segment on its side, on the outer
    // side both reach it at the joint, so each texel is drawn once with the same profile
    // (within reach of a path that bends less sharply than the reach). Sharper joints leave
    // both segments their caps.
    std::vector<Vec2> bisector(kept.size(), Vec2::Zero());  // zero: no split at this joint
    for (size_t j = 1; j + 1 < kept.size(); ++j) {
      const Vec2 in = px[kept[j]] - px[kept[j - 1]], out_dir = px[kept[j + 1]] - px[kept[j]];
      if (in.norm() < 1e-12 || out_dir.norm() < 1e-12) continue;
      const Vec2 u_in = in.normalized(), u_out = out_dir.normalized();
      if (u_in.dot(u_out) > 0.0) bisector[j] = u_in + u_out;
    }
    const StreakPath sp{path, px, kept, bisector, ps, span, reach, inv_s2};
    for (size_t j = 1; j < kept.size(); ++j) draw_segment(sp, j, p, N, gauss.data(), streak);
  }
}

}  // namespace

core::Image petal_texture(const FlatSheet& s, const PetalTextureParams& p, core::Random& rng) {
  const std::vector<double> tau = petal_density(s, p, rng);
  const int N = p.size;
  const TexelMap to_px{s.length, s.width, N};
  // Smooth fields per vertex, rasterised; texels outside the sheet keep density 1. The two
  // fields live on between calls (one pair a thread): allocated and freed each time, their
  // 128 KiB each sat at the allocator's mmap threshold, and each flower paid the kernel to map,
  // clear and unmap them. Fields of textures above 256 x 256 are let go after the call.
  thread_local std::vector<double> dens, streak;
  dens.assign(static_cast<size_t>(N) * N, 1.0);
  rasterise_density(s, tau, to_px, dens);
  draw_streaks(s, p, rng, to_px, streak);
  core::Image img(N, N);
  const Pigment pig(p.color);
  // Rows clear of the root take the pigment's colour as it is (a lookup); rows near the root
  // blend it with the root colour.
  for (size_t i = 0; i < dens.size(); ++i) dens[i] *= 1.0 + streak[i];
  const PigmentBytes bytes(pig, dens);
  for (int y = 0; y < N; ++y) {
    const double x01 = 1.0 - (y + 0.5) / N;
    const double r = p.root_mix * (1.0 - smoothstep(0.3 * p.root_width, p.root_width, x01));
    const double* tau_row = &dens[static_cast<size_t>(y) * N];
    if (r == 0.0) {
      for (int x = 0; x < N; ++x) bytes.put(img, x, y, tau_row[x]);
      continue;
    }
    for (int x = 0; x < N; ++x) img.set_linear(x, y, (1.0 - r) * pig(tau_row[x]) + r * p.root_color);
  }
  if (dens.size() > 256u * 256u) {
    dens = {};
    streak = {};
  }
  // Spots: soft discs of the spot colour over the inner half of the petal, denser toward the
  // midrib and the base (a lily's papillae), drawn last; their own random stream, so a petal
  // without spots is the same texture as before.
  if (p.spot_num > 0) {
    core::Random srng(rng.below(0xffffffffu), 0x5907);
    const double r_px = std::max(0.8, p.spot_size * N);
    for (int k = 0; k < p.spot_num; ++k) {
      const double along = srng.uniform(0.12, 0.55), across = 0.5 * srng.uniform(-0.55, 0.55) * (1.0 - along);
      const double cx = (0.5 + across) * N, cy = (1.0 - along) * N, rad = r_px * srng.uniform(0.6, 1.3);
      const int x0 = std::max(0, static_cast<int>(cx - rad - 1)), x1 = std::min(N - 1, static_cast<int>(cx + rad + 1));
      const int y0 = std::max(0, static_cast<int>(cy - rad - 1)), y1 = std::min(N - 1, static_cast<int>(cy + rad + 1));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy) / rad;
          if (d >= 1.0) continue;
          const double w = 1.0 - smoothstep(0.55, 1.0, d);
          uint8_t* px = img.pixel(x, y);
          core::Vec3 c;
          for (int j = 0; j < 3; ++j) c[j] = (1.0 - w) * core::srgb_to_linear(px[j] / 255.0) + w * p.spot_color[j];
          img.set_linear(x, y, c);
        }
    }
  }
  return img;
}

core::Image leaf_texture(const SheetOutline& o, const LeafTextureParams& p, core::Random& rng) {
  const int N = p.size;
  core::Image img(N, N);
  const double L = o.length, W = std::max(o.max_width(), 1e-12), half = 0.5 * W;
  const ValueNoise noise(rng, 8);
  const Pigment pig(p.color);
  // Side veins leave the midrib at evenly spaced points and run toward the tip at 50 degrees.
  std::vector<double> starts;
  for (int i = 0; i < p.vein_num; ++i) starts.push_back((0.08 + 0.8 * (i + 0.5) / p.vein_num) * L);
  const double slope = std::tan(core::deg_to_rad(50.0)), sin_slope = std::sin(core::deg_to_rad(50.0));
  const double vw = p.vein_width * half;
  // What depends on the row alone is worked out once a row: the edges, the colour-change
  // curves, and where each side vein crosses the row and how wide it is there, a side each.
  struct SideVein {
    double expect;      // the vein's distance from the midrib on this row
    double inv_w[2];    // 1 / its half-profile width, right and left
    bool within[2];     // inside the outline on that side
  };
  std::vector<SideVein> veins;
  thread_local std::vector<double> taus;  // kept between calls, as the petal's fields
  taus.resize(static_cast<size_t>(N) * N);
  for (int y = 0; y < N; ++y) {
    const double x = (1.0 - (y + 0.5) / N) * L;
    const double wr = o.right_at(x), wl = o.left_at(x);
    double curves = 1.0;
    for (int c = 0; c < p.curve_num; ++c) {
      const double at = (c + 1.0) / (p.curve_num + 1.0) * L;
      const double e = (x - at) / (0.12 * L);
      curves *= 1.0 + (p.curve_weight - 1.0) * std::exp(-e * e);
    }
    const double inv_mid = 1.0 / (vw * (1.2 - 0.7 * x / L));  // the midrib tapers to the tip
    // Side veins: z = (x - x0) / slope ... in the leaf's plane, curving toward the edge; the
    // ones that have not left the midrib yet (x < x0) are not on this row.
    veins.clear();
    for (double x0 : starts) {
      const double along = x - x0;
      if (along < 0) continue;
      SideVein sv;
      sv.expect = along / slope * (1.0 + 0.6 * along / L);
      for (int side = 0; side < 2; ++side) {
        const double w = side == 0 ? wr : wl;
        sv.within[side] = sv.expect <= w;
        sv.inv_w[side] = sin_slope / (0.6 * vw * (1.0 - 0.7 * sv.expect / std::max(w, 1e-12)));
      }
      veins.push_back(sv);
    }
    for (int px = 0; px < N; ++px) {
      const double z = ((px + 0.5) / N - 0.5) * W;
      const int side = z >= 0 ? 0 : 1;
      const double w = side == 0 ? wr : wl;
      const double az = std::abs(z);
      const double mz = az * inv_mid;
      double vein = mz < 4.0 ? std::exp(-mz * mz) : 0.0;
      if (az <= w)  // beyond the edge no texel is seen
        for (const SideVein& sv : veins) {
          if (!sv.within[side]) continue;
          const double d = std::abs(az - sv.expect) * sv.inv_w[side];
          if (d < 4.0) vein = std::max(vein, 0.8 * std::exp(-d * d));
        }
      double tau = 1.0 + (p.vein_weight - 1.0) * vein;
      const double to_edge = std::max(0.0, w - az);
      tau *= 1.0 + (p.contour_weight - 1.0) * (1.0 - smoothstep(0.0, std::max(1e-9, p.contour_width * half), to_edge));
      tau *= curves;
      tau *= 1.0 + p.weight_random * noise((px + 0.5) / N, (y + 0.5) / N);
      taus[static_cast<size_t>(y) * N + px] = tau;
    }
  }
  const PigmentBytes bytes(pig, taus);
  for (int y = 0; y < N; ++y)
    for (int x = 0; x < N; ++x) bytes.put(img, x, y, taus[static_cast<size_t>(y) * N + x]);
  if (taus.size() > 256u * 256u) taus = {};
  return img;
}

core::Image disturbed_texture(const Vec3& color, double weight_random, core::Random& rng, int size, const Vec3* right_half) {
  core::Image img(size, size);
  const ValueNoise coarse(rng, 4), fine(rng, 16);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double u = (x + 0.5) / size, v = (y + 0.5) / size;
      const Vec3 base = (right_half && u >= 0.5) ? *right_half : color;
      const double t = 1.0 + weight_random * (0.7 * coarse(u, v) + 0.3 * fine(u, v));
      img.set_linear(x, y, base * t);
    }
  return img;
}

}  // namespace anthesis::procedural
