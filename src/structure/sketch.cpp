#include "structure/sketch.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/bspline.h"
#include "core/error.h"
#include "core/mesh_edges.h"
#include "core/planar_mesh.h"
#include "core/shapes.h"

namespace anthesis::structure {

using core::Mat3;
using core::Polyline;
using core::TriangleMesh;
using core::Vec2;
using core::Vec3;
using flower::OrganKind;

namespace {

std::string label(const ComponentSketch& s) {
  std::string n(flower::organ_kind_name(s.kind));
  if (!s.name.empty()) n += " '" + s.name + "'";
  return n;
}

void check_view(const View& v, const std::string& what) {
  if (!(v.units > 0) || !std::isfinite(v.units)) throw InputError(what + ": view units must be > 0");
  if (!v.matrix.allFinite()) throw InputError(what + ": the view matrix is not finite");
  if (!is_rigid(v.matrix)) throw InputError(what + ": the view matrix must be rigid (a rotation and a translation)");
}

std::vector<Vec3> world_points(const Stroke& s, const std::string& what) {
  check_view(s.view, what);
  std::vector<Vec3> out;
  out.reserve(s.points.size());
  for (const Vec2& p : s.points) {
    if (!p.allFinite()) throw InputError(what + ": a point is not finite");
    const core::Vec4 w = s.view.matrix * core::Vec4(p.x() * s.view.units, p.y() * s.view.units, 0.0, 1.0);
    if (out.empty() || (w.head<3>() - out.back()).norm() > 0) out.push_back(w.head<3>());
  }
  if (out.size() < 2) throw InputError(what + ": needs at least 2 distinct points");
  return out;
}

Vec3 view_normal(const View& v) {
  const Vec3 n = v.matrix.block<3, 1>(0, 2);
  if (!(n.norm() > 0)) throw InputError("a view matrix has no plane normal (column 2 is zero)");
  return n.normalized();
}

/// Evenly resampled by arc length, then smoothed twice with the ends fixed: strokes come from a
/// hand and carry its tremor.
Polyline smooth_stroke(const std::vector<Vec3>& pts, int count, const std::string& what) {
  Polyline pl{pts, false};
  if (!(pl.length() > 0)) throw InputError(what + ": the stroke has zero length");
  Polyline r = pl.resampled(count);
  for (int it = 0; it < 2; ++it) {
    std::vector<Vec3> q = r.points;
    for (size_t i = 1; i + 1 < q.size(); ++i) q[i] = 0.25 * r.points[i - 1] + 0.5 * r.points[i] + 0.25 * r.points[i + 1];
    r.points = q;
  }
  return r;
}

/// Rotation whose columns are the canonical axes in world coordinates: `main` becomes axis
/// `main_axis` (0 X, 1 Y), the view normal (made perpendicular) the next one.
Mat3 canonical_axes(const Vec3& main, const Vec3& normal, int main_axis) {
  Vec3 a = main.normalized();
  Vec3 n = normal - normal.dot(a) * a;
  n = n.norm() > 1e-9 ? Vec3(n.normalized()) : core::any_perpendicular(a);
  Mat3 r;
  if (main_axis == 1) {  // shafts: Y along, Z toward the viewer
    r.col(1) = a;
    r.col(2) = n;
    r.col(0) = a.cross(n);
  } else {  // sheets: X along, Y (upper side) toward the viewer
    r.col(0) = a;
    r.col(1) = n;
    r.col(2) = a.cross(n);
  }
  return r;
}

Vec3 to_canonical(const Mat3& r, const Vec3& origin, const Vec3& p) { return r.transpose() * (p - origin); }

Polyline to_canonical(const Mat3& r, const Vec3& origin, const Polyline& p) {
  Polyline out = p;
  for (Vec3& q : out.points) q = to_canonical(r, origin, q);
  return out;
}

void to_canonical(const Mat3& r, const Vec3& origin, TriangleMesh& m) {
  core::Mat4 t = core::Mat4::Identity();
  t.block<3, 3>(0, 0) = r.transpose();
  t.block<3, 1>(0, 3) = -(r.transpose() * origin);
  m.transform(t);
}

/// Orders b like a: both from the same end.
void match_direction(std::vector<Vec3>& a, std::vector<Vec3>& b) {
  const double same = (a.front() - b.front()).norm() + (a.back() - b.back()).norm();
  const double crossed = (a.front() - b.back()).norm() + (a.back() - b.front()).norm();
  if (crossed < same) std::reverse(b.begin(), b.end());
}

std::vector<double> radii_along(const Polyline& p, double r0, double r1) {
  const std::vector<double> s = p.arc_lengths();
  std::vector<double> r(s.size());
  for (size_t i = 0; i < s.size(); ++i) r[i] = r0 + (r1 - r0) * s[i] / s.back();
  return r;
}

bool segments_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  auto orient = [](const Vec2& p, const Vec2& q, const Vec2& r) {
    return (q.x() - p.x()) * (r.y() - p.y()) - (q.y() - p.y()) * (r.x() - p.x());
  };
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  return ((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0)) && o1 != 0 && o2 != 0 && o3 != 0 && o4 != 0;
}

double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

void require_strokes(const ComponentSketch& s, size_t n, const char* what) {
  if (s.strokes.size() != n)
    throw InputError(label(s) + ": needs " + std::to_string(n) + " strokes (" + what + "), got " + std::to_string(s.strokes.size()));
}

double default_radius(const std::vector<Vec3>& pts, double divisor) {
  core::Bounds b;
  for (const Vec3& p : pts) b.add(p);
  return b.diagonal() / divisor;
}

Component build_stem(const ComponentSketch& s) {
  require_strokes(s, 1, "the axis");
  const std::string what = label(s) + " stroke 0";
  const std::vector<Vec3> pts = world_points(s.strokes[0], what);
  const Polyline axis = smooth_stroke(pts, 32, what);
  const Vec3 start = axis.points.front(), end = axis.points.back();
  if (!((end - start).norm() > 0)) throw InputError(what + ": the stroke ends where it starts");
  const Mat3 r = canonical_axes(end - start, view_normal(s.strokes[0].view), 1);
  Component c;
  c.skeleton = to_canonical(r, start, axis);
  const double r0 = s.radius_bottom > 0 ? s.radius_bottom : default_radius(pts, 50.0);
  const double r1 = s.radius_top > 0 ? s.radius_top : 0.6 * r0;
  core::SweepOptions so;
  so.segments = 14;
  c.mesh = core::sweep_tube(c.skeleton, radii_along(c.skeleton, r0, r1), so);
  c.length = (end - start).norm();
  return c;
}

/// The two strokes of a revolution or a sheet, in world space, both from the same end,
/// resampled to `count` points and smoothed.
std::pair<Polyline, Polyline> stroke_pair(const ComponentSketch& s, const char* what, int count) {
  require_strokes(s, 2, what);
  std::vector<Vec3> a = world_points(s.strokes[0], label(s) + " stroke 0");
  std::vector<Vec3> b = world_points(s.strokes[1], label(s) + " stroke 1");
  match_direction(a, b);
  return {smooth_stroke(a, count, label(s) + " stroke 0"), smooth_stroke(b, count, label(s) + " stroke 1")};
}

Component build_revolution(const ComponentSketch& s) {
  const int k = 32;
  const auto [pa, pb] = stroke_pair(s, "left and right silhouettes", k);
  const Vec3 base = 0.5 * (pa.points.front() + pb.points.front());
  const Vec3 top = 0.5 * (pa.points.back() + pb.points.back());
  const double height = (top - base).norm();
  if (!(height > 0)) throw InputError(label(s) + ": the two silhouettes have no height between their ends");
  const Vec3 y = (top - base) / height;
  std::vector<Vec2> profile;
  double h0 = 0;
  for (int i = 0; i < k; ++i) {
    double h = 0, rad = 0;
    for (const Polyline* p : {&pa, &pb}) {
      const Vec3 d = p->points[static_cast<size_t>(i)] - base;
      const double hh = d.dot(y);
      h += 0.5 * hh;
      rad += 0.5 * (d - hh * y).norm();
    }
    if (i == 0) h0 = h;
    if (!profile.empty()) h = std::max(h, profile.back().y() + 1e-4 * height);
    profile.push_back({rad, h});
  }
  for (Vec2& p : profile) p.y() -= h0;
  const double tiny = 1e-3 * height;
  if (profile.front().x() < tiny) profile.front().x() = 0;
  else profile.insert(profile.begin(), Vec2(0, profile.front().y()));
  if (profile.back().x() < tiny) profile.back().x() = 0;
  else profile.push_back(Vec2(0, profile.back().y()));
  const double max_r = std::max_element(profile.begin(), profile.end(), [](const Vec2& p, const Vec2& q) { return p.x() < q.x(); })->x();
  if (!(max_r > tiny)) throw InputError(label(s) + ": the silhouettes coincide (no width to revolve)");
  Component c;
  core::RevolutionOptions ro;
  ro.segments = 24;
  c.mesh = core::surface_of_revolution(profile, ro);
  // The revolution runs about +Y from the base: the canonical frame already.
  const double len = profile.back().y();
  for (int i = 0; i <= 8; ++i) c.skeleton.points.push_back(Vec3(0, len * i / 8.0, 0));
  c.length = len;
  return c;
}

Component build_stamen(const ComponentSketch& s) {
  require_strokes(s, 2, "filament and closed anther outline");
  const std::string fw = label(s) + " stroke 0 (filament)", aw = label(s) + " stroke 1 (anther)";
  std::vector<Vec3> fil = world_points(s.strokes[0], fw);
  const Stroke& as = s.strokes[1];
  check_view(as.view, aw);
  if (as.points.size() < 3) throw InputError(aw + ": a closed outline needs at least 3 points");
  std::vector<Vec2> outline;
  for (const Vec2& p : as.points) {
    if (!p.allFinite()) throw InputError(aw + ": a point is not finite");
    outline.push_back(p * as.view.units);
  }
  if ((outline.front() - outline.back()).norm() < 1e-12) outline.pop_back();
  TriangleMesh anther;
  try {
    anther = inflate_outline(outline, s.inflation);
  } catch (const InputError& e) {
    throw InputError(aw + ": " + e.what());
  }
  anther.transform(as.view.matrix);
  const Vec3 centroid = anther.positions.empty() ? Vec3::Zero() : [&] {
    Vec3 c = Vec3::Zero();
    for (const Vec3& p : anther.positions) c += p;
    return Vec3(c / static_cast<double>(anther.positions.size()));
  }();
  if ((fil.front() - centroid).norm() < (fil.back() - centroid).norm() - 1e-12) std::reverse(fil.begin(), fil.end());
  // The filament runs into the anther's middle, so the two overlap (paper 002 merges them).
  if ((fil.back() - centroid).norm() > 0) fil.push_back(centroid);
  const Polyline axis = smooth_stroke(fil, 20, fw);
  const Vec3 start = axis.points.front();
  if (!((centroid - start).norm() > 0)) throw InputError(fw + ": the filament starts inside the anther");
  const Mat3 r = canonical_axes(centroid - start, view_normal(s.strokes[0].view), 1);
  Component c;
  c.skeleton = to_canonical(r, start, axis);
  const double r0 = s.radius_bottom > 0 ? s.radius_bottom : c.skeleton.length() / 70.0;
  const double r1 = s.radius_top > 0 ? s.radius_top : 0.6 * r0;
  core::SweepOptions so;
  so.segments = 8;
  c.mesh = core::sweep_tube(c.skeleton, radii_along(c.skeleton, r0, r1), so);
  to_canonical(r, start, anther);
  c.mesh.append(anther);
  c.length = 0;
  for (const Vec3& p : c.mesh.positions) c.length = std::max(c.length, p.y());
  return c;
}

Component build_sheet(const ComponentSketch& s) {
  const int nv = 10, nu = 5;
  const auto [pa, pb] = stroke_pair(s, "left and right boundaries, base to tip", nv);
  const Vec3 base = 0.5 * (pa.points.front() + pb.points.front());
  const Vec3 tip = 0.5 * (pa.points.back() + pb.points.back());
  const double length = (tip - base).norm();
  if (!(length > 0)) throw InputError(label(s) + ": the boundaries' base and tip coincide");
  const Vec3 n = view_normal(s.strokes[0].view);
  const Mat3 r = canonical_axes(tip - base, n, 0);
  const Vec3 up = r.col(1);
  double width = 0;
  std::vector<Vec3> control(static_cast<size_t>(nu * nv));
  for (int j = 0; j < nv; ++j) {
    Vec3 l = pa.points[static_cast<size_t>(j)], rr = pb.points[static_cast<size_t>(j)];
    if (j == 0) l = rr = base;
    if (j == nv - 1) l = rr = tip;
    const double w = (rr - l).norm();
    width = std::max(width, w);
    for (int i = 0; i < nu; ++i) {
      const double u = static_cast<double>(i) / (nu - 1);
      // cup > 0 lifts the edges toward the upper side (a bowl); the vein stays.
      const double lift = s.cup * (1.0 - 4.0 * u * (1.0 - u)) * w;
      control[static_cast<size_t>(i * nv + j)] = l + u * (rr - l) + lift * up;
    }
  }
  if (!(width > 1e-6 * length)) throw InputError(label(s) + ": the two boundaries coincide (the sheet has no width)");
  const core::BSplineSurface surf(control, nu, nv);
  const int su = 13, sv = 36;
  TriangleMesh m = surf.tessellate(su, sv);
  // The first and last rows (v = 0, 1) are the base and tip points: make them one vertex each.
  for (int i = 0; i < su; ++i) {
    m.positions[static_cast<size_t>(i * sv)] = base;
    m.positions[static_cast<size_t>(i * sv + sv - 1)] = tip;
  }
  m.weld_exact();
  std::vector<core::Triangle> kept;
  for (const core::Triangle& t : m.triangles)
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) kept.push_back(t);
  m.triangles = std::move(kept);
  m.remove_unused_vertices();
  to_canonical(r, base, m);
  Vec3 mean_n = Vec3::Zero();
  for (int t = 0; t < static_cast<int>(m.triangles.size()); ++t) mean_n += m.triangle_normal(t) * m.triangle_area(t);
  if (mean_n.y() < 0) m.flip_orientation();
  m.compute_normals();
  Component c;
  c.mesh = std::move(m);
  for (int k = 0; k <= 24; ++k) c.skeleton.points.push_back(to_canonical(r, base, surf.evaluate(0.5, k / 24.0)));
  c.length = length;
  return c;
}

}  // namespace

flower::Material default_material(OrganKind kind) {
  flower::Material m;
  switch (kind) {
    case OrganKind::Petal: m.base_color = {0.92, 0.42, 0.55, 1.0}; break;
    case OrganKind::Sepal: m.base_color = {0.18, 0.42, 0.10, 1.0}; break;
    case OrganKind::Stamen: m.base_color = {0.85, 0.55, 0.06, 1.0}; break;
    case OrganKind::Pistil: m.base_color = {0.55, 0.72, 0.22, 1.0}; break;
    case OrganKind::Receptacle: m.base_color = {0.30, 0.52, 0.12, 1.0}; break;
    default: m.base_color = {0.16, 0.38, 0.08, 1.0}; break;
  }
  m.double_sided = flower::is_sheet(kind);
  m.roughness = flower::is_sheet(kind) ? 0.55 : 0.7;
  return m;
}

bool is_rigid(const core::Mat4& m) {
  if (!m.allFinite()) return false;
  const Mat3 r = m.block<3, 3>(0, 0);
  return (r.transpose() * r - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-6 && r.determinant() > 0 &&
         (m.row(3) - core::Vec4(0, 0, 0, 1).transpose()).cwiseAbs().maxCoeff() == 0;
}

TriangleMesh inflate_outline(const std::vector<Vec2>& outline_in, double ratio, int boundary_points) {
  if (!(ratio > 0 && ratio <= 4)) throw InputError("inflation ratio = " + std::to_string(ratio) + " is outside (0, 4]");
  if (outline_in.size() < 3) throw InputError("a closed outline needs at least 3 points");
  std::vector<Vec3> pts3;
  for (const Vec2& p : outline_in) {
    if (!p.allFinite()) throw InputError("an outline point is not finite");
    pts3.push_back(Vec3(p.x(), p.y(), 0));
  }
  Polyline loop{pts3, true};
  if (!(loop.length() > 0)) throw InputError("the outline has zero length");
  const Polyline res = loop.resampled(std::max(boundary_points, 12));
  std::vector<Vec2> outline;
  for (const Vec3& p : res.points) outline.push_back(p.head<2>());
  const size_t nb = outline.size();
  for (size_t i = 0; i < nb; ++i)
    for (size_t j = i + 2; j < nb; ++j) {
      if (i == 0 && j == nb - 1) continue;
      if (segments_cross(outline[i], outline[(i + 1) % nb], outline[j], outline[(j + 1) % nb]))
        throw InputError("the closed outline crosses itself");
    }
  double area2 = 0;
  for (size_t i = 0; i < nb; ++i) {
    const Vec2& p = outline[i];
    const Vec2& q = outline[(i + 1) % nb];
    area2 += p.x() * q.y() - q.x() * p.y();
  }
  if (!(std::abs(area2) > 1e-12 * loop.length() * loop.length())) throw InputError("the closed outline encloses no area");

  core::PlanarMeshOptions po;
  po.max_edge = loop.length() / static_cast<double>(nb) * 1.2;
  core::PlanarMesh pm = core::mesh_polygon(outline, {}, po);
  // Teddy's sewing needs every interior edge to have an interior end: split chords (interior
  // edges between two outline vertices) at their midpoints until there are none.
  for (int pass = 0; pass < 8; ++pass) {
    const std::vector<bool> on_b = core::boundary_vertices(pm.triangles, pm.points.size());
    std::map<std::pair<int, int>, std::vector<int>> edge_tris;
    for (size_t t = 0; t < pm.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        const int a = pm.triangles[t][k], b = pm.triangles[t][(k + 1) % 3];
        edge_tris[{std::min(a, b), std::max(a, b)}].push_back(static_cast<int>(t));
      }
    std::vector<bool> touched(pm.triangles.size(), false);
    std::vector<core::Triangle> added;
    bool any = false;
    for (const auto& [e, tris] : edge_tris) {
      if (tris.size() != 2 || !on_b[static_cast<size_t>(e.first)] || !on_b[static_cast<size_t>(e.second)]) continue;
      if (touched[static_cast<size_t>(tris[0])] || touched[static_cast<size_t>(tris[1])]) continue;
      const int m = static_cast<int>(pm.points.size());
      pm.points.push_back(0.5 * (pm.points[static_cast<size_t>(e.first)] + pm.points[static_cast<size_t>(e.second)]));
      for (int t : tris) {
        core::Triangle& tri = pm.triangles[static_cast<size_t>(t)];
        int k = 0;
        while (!((tri[k] == e.first && tri[(k + 1) % 3] == e.second) || (tri[k] == e.second && tri[(k + 1) % 3] == e.first))) ++k;
        const int a = tri[k], b = tri[(k + 1) % 3], c = tri[(k + 2) % 3];
        tri = {a, m, c};
        added.push_back({m, b, c});
        touched[static_cast<size_t>(t)] = true;
      }
      any = true;
    }
    pm.triangles.insert(pm.triangles.end(), added.begin(), added.end());
    if (!any) break;
  }
  const size_t n = pm.points.size();
  const std::vector<bool> on_b = core::boundary_vertices(pm.triangles, n);
  std::vector<double> d(n, 0.0);
  for (size_t v = 0; v < n; ++v) {
    if (on_b[v]) continue;
    double best = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < nb; ++i) best = std::min(best, segment_distance(pm.points[v], outline[i], outline[(i + 1) % nb]));
    d[v] = best;
  }
  std::vector<std::vector<int>> adj(n);
  for (const core::Triangle& t : pm.triangles)
    for (int k = 0; k < 3; ++k) {
      adj[static_cast<size_t>(t[k])].push_back(t[(k + 1) % 3]);
      adj[static_cast<size_t>(t[(k + 1) % 3])].push_back(t[k]);
    }
  // w: the distance at the chordal axis, reached by climbing the distance field while it
  // rises at least half as fast as the path goes (across the spine it rises at slope 1).
  std::vector<double> z(n, 0.0);
  for (size_t v = 0; v < n; ++v) {
    size_t cur = v;
    for (size_t step = 0; step < n; ++step) {
      int next = -1;
      double best = 0.5;
      for (int u : adj[cur]) {
        const double len = (pm.points[static_cast<size_t>(u)] - pm.points[cur]).norm();
        if (len <= 0) continue;
        const double slope = (d[static_cast<size_t>(u)] - d[cur]) / len;
        if (slope > best) best = slope, next = u;
      }
      if (next < 0) break;
      cur = static_cast<size_t>(next);
    }
    const double w = std::max(d[cur], d[v]);
    z[v] = ratio * std::sqrt(std::max(0.0, d[v] * (2.0 * w - d[v])));
    // Next to the outline, rise at least half an edge: top and bottom then meet at a wedge
    // of a few tens of degrees, not at a sliver that rounding could make cross.
    if (!on_b[v])
      for (int u : adj[v])
        if (on_b[static_cast<size_t>(u)]) z[v] = std::max(z[v], 0.5 * ratio * (pm.points[static_cast<size_t>(u)] - pm.points[v]).norm());
  }
  TriangleMesh out;
  std::vector<int> top(n), bottom(n);
  for (size_t v = 0; v < n; ++v) top[v] = out.add_vertex(Vec3(pm.points[v].x(), pm.points[v].y(), z[v]));
  for (size_t v = 0; v < n; ++v) bottom[v] = on_b[v] ? top[v] : out.add_vertex(Vec3(pm.points[v].x(), pm.points[v].y(), -z[v]));
  for (const core::Triangle& t : pm.triangles) {
    // mesh_polygon's triangles are counter-clockwise in the plane: +Z on top.
    out.add_triangle(top[static_cast<size_t>(t[0])], top[static_cast<size_t>(t[1])], top[static_cast<size_t>(t[2])]);
    out.add_triangle(bottom[static_cast<size_t>(t[0])], bottom[static_cast<size_t>(t[2])], bottom[static_cast<size_t>(t[1])]);
  }
  out.compute_normals();
  return out;
}

Component build_component(const ComponentSketch& s) {
  if (s.strokes.empty()) throw InputError(label(s) + ": no strokes");
  Component c;
  switch (s.kind) {
    case OrganKind::Stem: c = build_stem(s); break;
    case OrganKind::Pistil:
    case OrganKind::Receptacle: c = build_revolution(s); break;
    case OrganKind::Stamen: c = build_stamen(s); break;
    case OrganKind::Petal:
    case OrganKind::Sepal: c = build_sheet(s); break;
    default:
      throw InputError(label(s) + ": strokes build stem, pistil, receptacle, stamen, petal or sepal components");
  }
  c.kind = s.kind;
  c.name = s.name;
  c.material = default_material(s.kind);
  if (s.color) {
    for (int k = 0; k < 4; ++k)
      if (!((*s.color)[k] >= 0 && (*s.color)[k] <= 1)) throw InputError(label(s) + ": color components must be in [0, 1]");
    c.material.base_color = *s.color;
  }
  c.mesh.check(label(s).c_str());
  if (c.mesh.triangles.empty()) throw InputError(label(s) + ": the strokes make no triangles");
  return c;
}

}  // namespace anthesis::structure
