// Constrained Delaunay meshing with CGAL; CGAL stays inside this file.
#include "core/planar_mesh.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace anthesis::core {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K, CGAL::Delaunay_mesh_vertex_base_2<K>>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<CDT>;
}  // namespace

namespace {
double orient(const Vec2& a, const Vec2& b, const Vec2& c) { return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x()); }
double point_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}
// Whether two segments cross or come within `tol` of each other.
bool segments_meet(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d, double tol) {
  const double d1 = orient(c, d, a), d2 = orient(c, d, b), d3 = orient(a, b, c), d4 = orient(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  return std::min({point_segment(a, c, d), point_segment(b, c, d), point_segment(c, a, b), point_segment(d, a, b)}) <= tol;
}
}  // namespace

bool is_simple_polygon(const std::vector<Vec2>& loop) {
  const size_t n = loop.size();
  if (n < 3) return false;
  // Points nearer than this (a billionth of the outline's size) count as touching: the
  // mesher's refinement fails on them as on a true touch.
  Vec2 lo_corner = loop[0], hi_corner = loop[0];
  for (const Vec2& p : loop) lo_corner = lo_corner.cwiseMin(p), hi_corner = hi_corner.cwiseMax(p);
  const double tol = 1e-9 * (hi_corner - lo_corner).norm();
  // Segments by their leftmost x; each is tested against those whose x-ranges overlap it.
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  auto lo = [&](size_t i) { return std::min(loop[i].x(), loop[(i + 1) % n].x()); };
  auto hi = [&](size_t i) { return std::max(loop[i].x(), loop[(i + 1) % n].x()); };
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return lo(a) < lo(b); });
  for (size_t u = 0; u < n; ++u) {
    const size_t i = order[u];
    for (size_t v = u + 1; v < n && lo(order[v]) <= hi(i) + tol; ++v) {
      const size_t j = order[v];
      const bool next = (i + 1) % n == j, prev = (j + 1) % n == i;
      const Vec2 &a = loop[i], &b = loop[(i + 1) % n], &c = loop[j], &d = loop[(j + 1) % n];
      if (next || prev) {
        // Neighbours share a point; they may not fold back along each other.
        const Vec2& shared = next ? b : a;
        const Vec2& p = next ? a : b;
        const Vec2& q = next ? d : c;
        const Vec2 u1 = p - shared, u2 = q - shared;
        if (std::abs(u1.x() * u2.y() - u1.y() * u2.x()) <= tol * (u1.norm() + u2.norm()) && u1.dot(u2) > 0) return false;
        continue;
      }
      if (segments_meet(a, b, c, d, tol)) return false;
    }
  }
  return true;
}

PlanarMesh mesh_polygon(const std::vector<Vec2>& outline, const std::vector<std::vector<Vec2>>& constraints,
                        const PlanarMeshOptions& opt) {
  if (outline.size() < 3) throw InputError("mesh_polygon: the outline has " + std::to_string(outline.size()) + " points");
  if (!(opt.max_edge > 0.0) || !std::isfinite(opt.max_edge)) throw InputError("mesh_polygon: max_edge must be positive");
  for (const Vec2& p : outline)
    if (!p.allFinite()) throw InputError("mesh_polygon: the outline has a non-finite point");
  // CGAL's mesher assumes what its precondition says and crashes on an outline that crosses or
  // touches itself, so that is refused here.
  if (!is_simple_polygon(outline)) throw InputError("mesh_polygon: the outline crosses or touches itself");
  CDT cdt;
  auto insert_chain = [&](const std::vector<Vec2>& pts, bool closed) {
    std::vector<CDT::Vertex_handle> vh;
    for (const Vec2& p : pts) {
      if (!p.allFinite()) throw InputError("mesh_polygon: a constraint has a non-finite point");
      // A chain's next point is near its last: the point location starts there.
      const K::Point_2 q(p.x(), p.y());
      vh.push_back(vh.empty() ? cdt.insert(q) : cdt.insert(q, vh.back()->face()));
    }
    const size_t n = vh.size();
    for (size_t i = 0; i + (closed ? 0 : 1) < n; ++i) {
      const auto a = vh[i], b = vh[(i + 1) % n];
      if (a != b) cdt.insert_constraint(a, b);
    }
  };
  insert_chain(outline, true);
  for (const auto& c : constraints)
    if (c.size() >= 2) insert_chain(c, false);
  if (opt.seed_lattice) {
    // Interior points on a triangular lattice of spacing 0.9 max_edge, kept half a spacing
    // away from every segment: most triangles then meet the criteria at once, and the mesher
    // only repairs the band along the boundary (several times faster than refining from the
    // outline alone, with the same guarantees).
    const double h = 0.9 * opt.max_edge;
    std::vector<std::pair<Vec2, Vec2>> segs;
    for (size_t i = 0; i < outline.size(); ++i) segs.emplace_back(outline[i], outline[(i + 1) % outline.size()]);
    for (const auto& c : constraints)
      for (size_t i = 1; i < c.size(); ++i) segs.emplace_back(c[i - 1], c[i]);
    Vec2 lo = outline.front(), hi = outline.front();
    for (const Vec2& p : outline) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    auto inside = [&](const Vec2& q) {  // crossing number against the outline
      bool in = false;
      for (size_t i = 0, j = outline.size() - 1; i < outline.size(); j = i++) {
        const Vec2 &a = outline[i], &b = outline[j];
        if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x()) in = !in;
      }
      return in;
    };
    std::vector<K::Point_2> seeds;
    const double dy = h * std::sqrt(3.0) / 2.0;
    const long rows = static_cast<long>((hi.y() - lo.y()) / dy) + 1, cols = static_cast<long>((hi.x() - lo.x()) / h) + 2;
    // Segments binned in cells of size h (a segment in every cell its box touches, grown by
    // half a spacing), so a lattice point looks only at the segments of its own cell.
    const long gx = cols + 2, gy = static_cast<long>((hi.y() - lo.y()) / h) + 3;
    std::vector<std::vector<int>> grid(rows * cols < 4'000'000 ? static_cast<size_t>(gx * gy) : 0);
    auto cell = [&](double v, double origin, long n) { return std::clamp(static_cast<long>(std::floor((v - origin) / h)), 0L, n - 1); };
    if (!grid.empty())
      for (size_t i = 0; i < segs.size(); ++i) {
        const Vec2 a = segs[i].first.cwiseMin(segs[i].second), b = segs[i].first.cwiseMax(segs[i].second);
        for (long y = cell(a.y() - 0.5 * h, lo.y(), gy); y <= cell(b.y() + 0.5 * h, lo.y(), gy); ++y)
          for (long x = cell(a.x() - 0.5 * h, lo.x(), gx); x <= cell(b.x() + 0.5 * h, lo.x(), gx); ++x)
            grid[static_cast<size_t>(y * gx + x)].push_back(static_cast<int>(i));
      }
    auto clear = [&](const Vec2& q) {
      for (int i : grid[static_cast<size_t>(cell(q.y(), lo.y(), gy) * gx + cell(q.x(), lo.x(), gx))]) {
        const auto& [a, b] = segs[i];
        const Vec2 ab = b - a;
        const double t = std::clamp((q - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
        if ((q - (a + t * ab)).squaredNorm() < 0.25 * h * h) return false;
      }
      return true;
    };
    if (!grid.empty())
      for (long r = 0; r <= rows; ++r)
        for (long c = 0; c <= cols; ++c) {
          const Vec2 q(lo.x() + (c + (r % 2 ? 0.5 : 0.0)) * h, lo.y() + r * dy);
          if (clear(q) && inside(q)) seeds.emplace_back(q.x(), q.y());
        }
    cdt.insert(seeds.begin(), seeds.end());
  }
  // Refine step by step with a bound: sharp input angles (a narrow petal's tip, split by its
  // vein) make Ruppert-style refinement add points there for a very long time. The bound is
  // generous (ten times the points the size criterion alone asks for).
  double area = 0.0;
  for (size_t i = 0; i < outline.size(); ++i) {
    const Vec2& a = outline[i];
    const Vec2& b = outline[(i + 1) % outline.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  const double expected = std::abs(0.5 * area) / (0.43 * opt.max_edge * opt.max_edge);
  const long limit = 200 + static_cast<long>(10.0 * std::min(expected, 1e7)) + 4 * static_cast<long>(outline.size());
  CGAL::Delaunay_mesher_2<CDT, Criteria> mesher(cdt, Criteria(opt.shape_bound, opt.max_edge));
  mesher.init();
  for (long step = 0; step < limit && !mesher.is_refinement_done(); ++step) mesher.step_by_step_refine_mesh();
  PlanarMesh out;
  // Vertices numbered in the order the domain's faces first use them, through the index each
  // vertex carries.
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) v->info() = -1;
  out.triangles.reserve(cdt.number_of_faces());
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    Triangle t;
    for (int k = 0; k < 3; ++k) {
      const auto v = f->vertex(k);
      if (v->info() < 0) {
        v->info() = static_cast<int>(out.points.size());
        out.points.emplace_back(v->point().x(), v->point().y());
      }
      t[k] = v->info();
    }
    out.triangles.push_back(t);
  }
  return out;
}

}  // namespace anthesis::core
