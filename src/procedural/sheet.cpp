#include "procedural/sheet.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/bspline.h"
#include "core/check.h"
#include "core/error.h"
#include "core/mesh_edges.h"
#include "core/planar_mesh.h"
#include "core/skinning.h"

namespace anthesis::procedural {

using core::smoothstep;

using core::Vec2;
using core::Vec3;

namespace {

void range(const char* what, const char* name, double v, double lo, double hi) {
  core::require_range(std::string(what) + "." + name, v, lo, hi);
}

/// Centre of the feasible region for a control point at fraction t along the vein: rises from
/// the base width to 1 at `widest_at`, then falls to 0 at the tip, rounder or more pointed.
double envelope(double t, const OutlineParams& p) {
  const double w = p.widest_at;
  if (t <= w) return p.base_width + (1.0 - p.base_width) * std::pow(std::sin(0.5 * core::kPi * t / w), 0.8);
  const double q = (t - w) / (1.0 - w);
  return std::pow(std::max(0.0, std::cos(0.5 * core::kPi * q)), 0.35 + 1.3 * p.tip_sharpness);
}

/// One side: control points in the feasible region, a clamped cubic B-spline through them,
/// sampled into half-widths at `xs`.
std::vector<double> side(const OutlineParams& p, core::Random& rng, const std::vector<double>& xs) {
  const double half = 0.5 * p.width;
  std::vector<Vec3> ctrl;
  ctrl.emplace_back(0.0, p.base_width * half, 0.0);
  for (int i = 1; i <= p.control_points; ++i) {
    const double t = static_cast<double>(i) / (p.control_points + 1);
    const double tx = std::clamp(t + rng.jitter(0.3 * p.jitter / (p.control_points + 1)), 0.01, 0.99);
    const double e = envelope(tx, p) * (1.0 + rng.jitter(p.jitter));
    // A B-spline stays inside its control polygon; lift the polygon so the curve reaches the width.
    ctrl.emplace_back(tx * p.length, 1.12 * e * half, 0.0);
  }
  ctrl.emplace_back(p.length, 0.0, 0.0);
  const core::BSplineCurve curve(ctrl, core::KnotType::Clamped, 3);
  const std::vector<Vec3> pts = curve.sample(256);
  // x is monotone along the curve: control x increase and B-splines diminish variation.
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

/// Tooth patterns on the unit region: height in [0, 1] over t in [0, 1) (Fig. 3).
double tooth(int pattern, double t) {
  switch (pattern) {
    case 1: return std::sin(core::kPi * t);                                     // round
    case 2: return t < 0.6 ? std::min(t / 0.45, (0.6 - t) / 0.15) : 0.5 * std::sin(core::kPi * (t - 0.6) / 0.4);  // double
    case 3: return std::sqrt(std::max(0.0, std::sin(core::kPi * t)));           // crenate
    default: return t < 0.75 ? t / 0.75 : (1.0 - t) / 0.25;                     // sharp, pointing to the tip
  }
}

}  // namespace

void check_outline_params(const OutlineParams& p, const char* what) {
  range(what, "length", p.length, 1e-5, 100.0);
  range(what, "width", p.width, 1e-5, 100.0);
  range(what, "control_points", p.control_points, 3, 10);
  range(what, "widest_at", p.widest_at, 0.1, 0.9);
  range(what, "base_width", p.base_width, 0.0, 0.99);
  range(what, "tip_sharpness", p.tip_sharpness, 0.0, 1.0);
  range(what, "jitter", p.jitter, 0.0, 0.5);
  range(what, "teeth", p.teeth, 1, 100);
  range(what, "tooth_height", p.tooth_height, 0.0, 0.5);
  range(what, "tooth_pattern", p.tooth_pattern, 0, 3);
}

double SheetOutline::right_at(double q) const { return interp(x, right, q); }
double SheetOutline::left_at(double q) const { return interp(x, left, q); }

double SheetOutline::area() const {
  double a = 0.0;
  for (size_t i = 1; i < x.size(); ++i) a += 0.5 * (x[i] - x[i - 1]) * (right[i] + left[i] + right[i - 1] + left[i - 1]);
  return a;
}

double SheetOutline::max_width() const {
  double w = 0.0;
  for (size_t i = 0; i < x.size(); ++i) w = std::max(w, right[i] + left[i]);
  return w;
}

void SheetOutline::clamp(const std::function<double(double)>& max_half) {
  for (size_t i = 0; i < x.size(); ++i) {
    const double m = std::max(0.0, max_half(x[i]));
    right[i] = std::min(right[i], m);
    left[i] = std::min(left[i], m);
  }
}

SheetOutline sheet_outline(const OutlineParams& p, core::Random& rng) {
  check_outline_params(p, "sheet");
  SheetOutline o;
  o.length = p.length;
  const int n = 129;
  for (int i = 0; i < n; ++i) o.x.push_back(p.length * i / (n - 1));
  o.right = side(p, rng, o.x);
  o.left = p.symmetric ? o.right : side(p, rng, o.x);
  return o;
}

namespace {
/// The sheet's outline polygon (base, right side, tip, left side) and its vein chain, the
/// input of the mesher.
struct SheetPolygon {
  std::vector<Vec2> outline, vein;
};

SheetPolygon sheet_polygon(const SheetOutline& o, const OutlineParams& p, double max_edge) {
  const double L = o.length;
  if (!(max_edge > 0.0)) throw InputError("sheet: mesh size must be positive");
  // Boundary samples: dense enough for the teeth and for the curvature near the tip.
  const int teeth = p.serrate ? p.teeth : 0;
  const int n = std::max({24, static_cast<int>(std::ceil(2.0 * L / max_edge)), teeth * 8});
  const double toothh = p.tooth_height * p.width;
  auto edge_z = [&](double x, bool right) {
    const double w = right ? o.right_at(x) : o.left_at(x);
    if (!teeth) return w;
    const double s = x / L;
    const double window = smoothstep(0.02, 0.12, s) * smoothstep(0.98, 0.85, s);
    const double t = std::fmod(s * teeth, 1.0);
    return std::max(0.15 * w, w - toothh * (1.0 - tooth(p.tooth_pattern, t)) * window);
  };
  std::vector<Vec2> poly;
  auto push = [&](const Vec2& q) {
    if (poly.empty() || (poly.back() - q).norm() > 1e-9 * L) poly.push_back(q);
  };
  push(Vec2(0, 0));
  // Points of zero width would lie on the vein, a constraint of its own: leave them out
  // (the outline then runs straight to the next point or the tip).
  // Near the tip, points that would make the tip angle sharper than 2 x 12 degrees are left
  // out too: the mesher can only meet its angle bound there with slivers.
  const double min_z = 1e-3 * std::max(o.max_width(), 1e-12);
  const double tip_slope = std::tan(core::deg_to_rad(12.0));
  auto keep = [&](double x, double z) { return z > min_z && z >= tip_slope * (L - x) * smoothstep(0.6, 0.9, x / L); };
  for (int i = 0; i < n; ++i) {  // right side, base to just before the tip
    const double x = L * i / n, z = edge_z(x, true);
    if (keep(x, z)) push(Vec2(x, z));
  }
  push(Vec2(L, 0));
  for (int i = n - 1; i >= 0; --i) {  // left side, tip to base
    const double x = L * i / n, z = edge_z(x, false);
    if (keep(x, z)) push(Vec2(x, -z));
  }
  if ((poly.back() - poly.front()).norm() <= 1e-9 * L) poly.pop_back();
  // The vein constraint stops one mesh size short of the tip: three constraints meeting at a
  // sharp tip make Ruppert refinement split edges there without end. The tip vertex still
  // ends the vein.
  std::vector<Vec2> vein;
  const double vein_end = std::max(0.5 * L, L - 1.2 * max_edge);
  const int nv = std::max(2, static_cast<int>(std::ceil(vein_end / max_edge)) + 1);
  for (int i = 0; i < nv; ++i) vein.emplace_back(vein_end * i / (nv - 1), 0.0);
  return {std::move(poly), std::move(vein)};
}

/// The vertices on the vein (Z = 0, within the length), by increasing x.
std::vector<int> vein_vertices(const std::vector<Vec2>& points, double L) {
  std::vector<int> vein;
  for (int i = 0; i < static_cast<int>(points.size()); ++i)
    if (std::abs(points[i].y()) <= 1e-12 * L && points[i].x() >= -1e-12 && points[i].x() <= L * (1 + 1e-12)) vein.push_back(i);
  std::sort(vein.begin(), vein.end(), [&](int a, int b) { return points[a].x() < points[b].x(); });
  return vein;
}
}  // namespace

FlatSheet mesh_sheet(const SheetOutline& o, const OutlineParams& p, double max_edge) {
  const SheetPolygon sp = sheet_polygon(o, p, max_edge);
  core::PlanarMeshOptions mo;
  mo.max_edge = max_edge;
  const core::PlanarMesh pm = core::mesh_polygon(sp.outline, {sp.vein}, mo);
  FlatSheet f;
  f.length = o.length;
  f.width = std::max(o.max_width(), 1e-12);
  f.points = pm.points;
  f.triangles = pm.triangles;
  for (auto& t : f.triangles) std::swap(t[1], t[2]);  // counter-clockwise in (x, z) faces -Y: flip
  f.vein = vein_vertices(f.points, f.length);
  f.on_boundary = core::boundary_vertices(f.triangles, f.points.size());
  return f;
}

FlatSheet sheet_probe(const SheetOutline& o, const OutlineParams& p, double max_edge) {
  const SheetPolygon sp = sheet_polygon(o, p, max_edge);
  FlatSheet f;
  f.length = o.length;
  f.width = std::max(o.max_width(), 1e-12);
  f.points = sp.outline;
  f.on_boundary.assign(f.points.size(), true);
  for (size_t i = 1; i < sp.vein.size(); ++i) {  // the vein's first point is the outline's
    f.points.push_back(sp.vein[i]);
    f.on_boundary.push_back(false);
  }
  f.vein = vein_vertices(f.points, f.length);
  return f;
}

FlatSheet narrowed(const FlatSheet& sheet, const std::vector<double>& x, const std::vector<double>& factor) {
  if (x.empty() || x.size() != factor.size()) throw InputError("sheet: narrowing needs one factor a station");
  FlatSheet s = sheet;
  for (Vec2& q : s.points) q.y() *= interp(x, factor, q.x());
  return s;
}

Rigging rigging_weights(const FlatSheet& s, double omega) {
  Rigging r;
  const size_t n = s.points.size();
  r.bones.resize(n);
  r.weights.resize(n);
  r.distances.resize(n);
  if (s.vein.empty()) throw InputError("sheet: the vein has no vertices");
  std::vector<std::pair<double, int>> d(s.vein.size());
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < s.vein.size(); ++j) d[j] = {(s.points[i] - s.points[s.vein[j]]).norm(), static_cast<int>(j)};
    const size_t k = std::min<size_t>(3, d.size());
    std::partial_sort(d.begin(), d.begin() + k, d.end());
    double sum = 0.0;
    for (size_t m = 0; m < 3; ++m) {
      const auto& e = d[std::min(m, k - 1)];
      r.bones[i][m] = e.second;
      r.distances[i][m] = e.first;
      sum += e.first;
    }
    for (size_t m = 0; m < 3; ++m) r.weights[i][m] = sum > 0.0 ? r.distances[i][m] / sum * omega : (m == 0 ? omega : 0.0);
  }
  return r;
}

VeinCurve VeinCurve::from_angles(double length, const std::function<double(double)>& angle, int samples) {
  VeinCurve c;
  c.length = length;
  c.angle.resize(samples);
  c.points.resize(samples);
  for (int i = 0; i < samples; ++i) c.angle[i] = angle(static_cast<double>(i) / (samples - 1));
  c.points[0] = Vec3::Zero();
  const double ds = length / (samples - 1);
  for (int i = 1; i < samples; ++i) {
    const double th = 0.5 * (c.angle[i] + c.angle[i - 1]);
    c.points[i] = c.points[i - 1] + ds * Vec3(std::cos(th), std::sin(th), 0.0);
  }
  return c;
}

VeinCurve VeinCurve::from_polyline(const std::vector<Vec3>& pts, int samples) {
  core::Polyline pl;
  pl.points = pts;
  const core::Polyline r = pl.resampled(samples);
  VeinCurve c;
  c.length = pl.length();
  c.points.resize(samples);
  c.angle.resize(samples);
  for (int i = 0; i < samples; ++i) c.points[i] = r.points[i] - r.points[0];
  for (int i = 0; i < samples; ++i) {
    const Vec3 d = r.points[std::min(i + 1, samples - 1)] - r.points[std::max(i - 1, 0)];
    c.angle[i] = std::atan2(d.y(), d.x());
  }
  return c;
}

Vec3 VeinCurve::point_at(double s) const {
  const double f = std::clamp(s / length, 0.0, 1.0) * (points.size() - 1);
  const size_t i = std::min(static_cast<size_t>(f), points.size() - 2);
  return points[i] + (f - i) * (points[i + 1] - points[i]);
}

double VeinCurve::angle_at(double s) const {
  const double f = std::clamp(s / length, 0.0, 1.0) * (angle.size() - 1);
  const size_t i = std::min(static_cast<size_t>(f), angle.size() - 2);
  return angle[i] + (f - i) * (angle[i + 1] - angle[i]);
}

Sheet pose_sheet(const FlatSheet& f, const Rigging& rig, const VeinCurve& curve, const PoseParams& p) {
  const double L = f.length, half = 0.5 * f.width;
  const double scale = curve.length / L;  // the vein keeps its length when fitted to the curve
  // One bone a vein vertex: from its flat rest place to the curve, turned to the curve's frame.
  std::vector<core::BoneMotion> bones(f.vein.size());
  for (size_t j = 0; j < f.vein.size(); ++j) {
    const double x = f.points[f.vein[j]].x();
    const double a = curve.angle_at(x * scale);
    bones[j].origin = Vec3(x, 0.0, 0.0);
    bones[j].target = curve.point_at(x * scale);
    bones[j].rotation << std::cos(a), -std::sin(a), 0.0, std::sin(a), std::cos(a), 0.0, 0.0, 0.0, 1.0;
  }
  Sheet out;
  core::TriangleMesh& m = out.mesh;
  m.positions.resize(f.points.size());
  m.uvs.resize(f.points.size());
  std::vector<core::SkinWeights> weights(f.points.size());
  for (size_t i = 0; i < f.points.size(); ++i) {
    const double x = f.points[i].x(), z = f.points[i].y();
    const double e = std::min(1.0, std::abs(z) / half);
    double y = p.wave * f.width * e * e * std::sin(2.0 * core::kPi * p.wave_count * (x / L + 0.5 * z / half) + p.wave_phase);
    double zz = z;
    if (std::abs(p.curl) > 1e-12) {  // bend the cross-section into an arc of curvature `curl`
      const double a = p.curl * z;
      y += (1.0 - std::cos(a)) / p.curl;
      zz = std::sin(a) / p.curl;
    }
    // The bones stretch the vein to the curve's length; the rest place along X scales with it.
    m.positions[i] = Vec3(x, y, zz);
    // Blend of the three nearest vein bones (Algorithm 1's neighbours), by inverse distance.
    core::SkinWeights& w = weights[i];
    w.count = 3;
    double wsum = 0.0;
    for (int k = 0; k < 3; ++k) {
      w.bone[k] = rig.bones[i][k];
      w.weight[k] = 1.0 / std::max(rig.distances[i][k], 1e-9 * L);
      wsum += w.weight[k];
    }
    for (int k = 0; k < 3; ++k) w.weight[k] /= wsum;
    m.uvs[i] = core::Vec2(z / f.width + 0.5, 1.0 - x / L);
  }
  if (std::abs(scale - 1.0) > 1e-12)
    for (size_t j = 0; j < bones.size(); ++j) bones[j].rotation = bones[j].rotation * core::Vec3(scale, 1.0, 1.0).asDiagonal();
  core::skin(m.positions, weights, bones);
  m.triangles = f.triangles;
  for (int j : f.vein) out.vein.points.push_back(m.positions[j]);
  if (p.chord_to_x) {
    const Vec3 tip = out.vein.points.back() - out.vein.points.front();
    const double phi = std::atan2(tip.y(), tip.x());
    const core::Mat3 r = Eigen::AngleAxisd(-phi, Vec3::UnitZ()).toRotationMatrix();
    for (Vec3& v : m.positions) v = r * v;
    for (Vec3& v : out.vein.points) v = r * v;
  }
  m.compute_normals();
  return out;
}

}  // namespace anthesis::procedural
