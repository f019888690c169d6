#include "procedural/sheet.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/bspline.h"
#include "core/error.h"

namespace anthesis::procedural {

using core::Vec3;

namespace {

void range(const char* what, const char* name, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi))
    throw InputError(std::string(what) + "." + name + " = " + std::to_string(v) + " is outside [" + std::to_string(lo) +
                     ", " + std::to_string(hi) + "]");
}

/// The centre of the feasible region for a control point at fraction t along the vein:
/// rises from the base width to 1 at `widest_at`, then falls to 0 at the tip, rounder or
/// more pointed by `tip_sharpness`.
double envelope(double t, const SheetParams& p) {
  const double w = p.widest_at;
  if (t <= w) return p.base_width + (1.0 - p.base_width) * std::pow(std::sin(0.5 * core::kPi * t / w), 0.8);
  const double q = (t - w) / (1.0 - w);
  return std::pow(std::max(0.0, std::cos(0.5 * core::kPi * q)), 0.35 + 1.3 * p.tip_sharpness);
}

std::vector<double> side(const SheetParams& p, core::Random& rng, const std::vector<double>& xs) {
  const double half = 0.5 * p.width;
  std::vector<Vec3> ctrl;
  ctrl.emplace_back(0.0, p.base_width * half, 0.0);
  for (int i = 1; i <= p.control_points; ++i) {
    const double t = static_cast<double>(i) / (p.control_points + 1);
    // Feasible region: +-jitter around the envelope in width, and a little along the vein.
    const double tx = std::clamp(t + rng.jitter(0.3 * p.jitter / (p.control_points + 1)), 0.01, 0.99);
    const double e = envelope(tx, p) * (1.0 + rng.jitter(p.jitter));
    // Points of a B-spline pull the curve in; lift the control polygon so the widest point of
    // the curve reaches the asked width.
    ctrl.emplace_back(tx * p.length, 1.12 * e * half, 0.0);
  }
  ctrl.emplace_back(p.length, 0.0, 0.0);
  const core::BSplineCurve curve(ctrl, core::KnotType::Clamped, 3);
  const std::vector<Vec3> pts = curve.sample(256);
  // x is monotone along the curve (control x increase, and B-splines diminish variation).
  std::vector<double> out(xs.size());
  size_t j = 1;
  for (size_t i = 0; i < xs.size(); ++i) {
    while (j + 1 < pts.size() && pts[j].x() < xs[i]) ++j;
    const Vec3 &a = pts[j - 1], &b = pts[j];
    const double f = b.x() > a.x() ? std::clamp((xs[i] - a.x()) / (b.x() - a.x()), 0.0, 1.0) : 0.0;
    out[i] = std::max(0.0, a.y() + f * (b.y() - a.y()));
  }
  out.back() = 0.0;
  return out;
}

double interp(const std::vector<double>& x, const std::vector<double>& y, double q) {
  if (q <= x.front()) return y.front();
  if (q >= x.back()) return y.back();
  const size_t j = std::upper_bound(x.begin(), x.end(), q) - x.begin();
  const double f = (q - x[j - 1]) / (x[j] - x[j - 1]);
  return y[j - 1] + f * (y[j] - y[j - 1]);
}

}  // namespace

void check_sheet_params(const SheetParams& p, const char* what) {
  range(what, "length", p.length, 1e-4, 10.0);
  range(what, "width", p.width, 1e-4, 10.0);
  range(what, "control_points", p.control_points, 3, 10);
  range(what, "widest_at", p.widest_at, 0.1, 0.9);
  range(what, "base_width", p.base_width, 0.0, 0.99);
  range(what, "tip_sharpness", p.tip_sharpness, 0.0, 1.0);
  range(what, "jitter", p.jitter, 0.0, 0.5);
  range(what, "curl", p.curl, -3.0, 3.0);
  range(what, "cup", p.cup, -2.0, 2.0);
  range(what, "wave", p.wave, 0.0, 0.5);
  range(what, "wave_count", p.wave_count, 0.0, 20.0);
  range(what, "rows", p.rows, 2, 400);
  range(what, "columns", p.columns, 1, 200);
}

double SheetOutline::right_at(double q) const { return interp(x, right, q); }
double SheetOutline::left_at(double q) const { return interp(x, left, q); }

double SheetOutline::area() const {
  double a = 0.0;
  for (size_t i = 1; i < x.size(); ++i) a += 0.5 * (x[i] - x[i - 1]) * (right[i] + left[i] + right[i - 1] + left[i - 1]);
  return a;
}

SheetOutline sheet_outline(const SheetParams& p, core::Random& rng) {
  check_sheet_params(p, "sheet");
  SheetOutline o;
  o.length = p.length;
  const int n = 129;
  for (int i = 0; i < n; ++i) o.x.push_back(p.length * i / (n - 1));
  o.right = side(p, rng, o.x);
  o.left = p.symmetric ? o.right : side(p, rng, o.x);
  return o;
}

Sheet build_sheet(const SheetOutline& outline, const SheetParams& p, core::Random& rng) {
  check_sheet_params(p, "sheet");
  const int R = p.rows, C = p.columns;
  const double L = outline.length, half = 0.5 * p.width;
  // The vein: a planar curve in XY whose angle grows as s^1.6 to `curl` at the tip.
  const int steps = 512;
  std::vector<Vec3> vein_pts(steps + 1);
  std::vector<double> theta(steps + 1);
  vein_pts[0] = Vec3::Zero();
  for (int i = 0; i <= steps; ++i) theta[i] = p.curl * std::pow(static_cast<double>(i) / steps, 1.6);
  for (int i = 1; i <= steps; ++i) {
    const double th = 0.5 * (theta[i] + theta[i - 1]);
    vein_pts[i] = vein_pts[i - 1] + (L / steps) * Vec3(std::cos(th), std::sin(th), 0.0);
  }
  auto frame_at = [&](double x, Vec3& c, Vec3& n) {
    const double f = std::clamp(x / L, 0.0, 1.0) * steps;
    const int i = std::min(static_cast<int>(f), steps - 1);
    const double t = f - i;
    c = vein_pts[i] + t * (vein_pts[i + 1] - vein_pts[i]);
    const double th = theta[i] + t * (theta[i + 1] - theta[i]);
    n = Vec3(-std::sin(th), std::cos(th), 0.0);
  };
  const double phase = rng.uniform(0.0, 2.0 * core::kPi);
  Sheet s;
  core::TriangleMesh& m = s.mesh;
  // Rows are denser toward the tip, where the outline turns fastest.
  auto row_x = [&](int j) {
    const double u = static_cast<double>(j) / R;
    return L * (0.8 * u + 0.2 * (1.0 - (1.0 - u) * (1.0 - u)));
  };
  for (int j = 0; j < R; ++j) {
    const double x = row_x(j);
    Vec3 c, n;
    frame_at(x, c, n);
    const double wr = outline.right_at(x), wl = outline.left_at(x);
    for (int k = -C; k <= C; ++k) {
      const double f = static_cast<double>(k) / C;
      const double z = f >= 0 ? f * wr : f * wl;
      const double lift = p.cup * z * z / half;
      const double edge = f * f;
      const double ruffle = p.wave * p.width * edge * std::sin(2.0 * core::kPi * p.wave_count * (x / L + 0.5 * f) + phase);
      m.positions.push_back(c + Vec3(0, 0, z) + n * (lift + ruffle));
      m.uvs.emplace_back(0.5 * (f + 1.0), 1.0 - x / L);
    }
    s.vein.points.push_back(c);
  }
  Vec3 tip, tip_n;
  frame_at(L, tip, tip_n);
  const int tip_index = m.add_vertex(tip);
  m.uvs.emplace_back(0.5, 0.0);
  s.vein.points.push_back(tip);
  const int W = 2 * C + 1;
  for (int j = 0; j + 1 < R; ++j)
    for (int k = 0; k + 1 < W; ++k) {
      const int a = j * W + k, b = a + 1, c = a + W + 1, d = a + W;
      m.add_triangle(a, b, c);
      m.add_triangle(a, c, d);
    }
  for (int k = 0; k + 1 < W; ++k) m.add_triangle((R - 1) * W + k, (R - 1) * W + k + 1, tip_index);
  m.compute_normals();
  return s;
}

}  // namespace anthesis::procedural
