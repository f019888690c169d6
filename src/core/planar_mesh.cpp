// Constrained Delaunay meshing with CGAL; CGAL stays inside this file.
#include "core/planar_mesh.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <map>
#include <string>

#include "core/error.h"

namespace anthesis::core {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Delaunay_mesh_vertex_base_2<K>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<CDT>;
}  // namespace

PlanarMesh mesh_polygon(const std::vector<Vec2>& outline, const std::vector<std::vector<Vec2>>& constraints,
                        const PlanarMeshOptions& opt) {
  if (outline.size() < 3) throw InputError("mesh_polygon: the outline has " + std::to_string(outline.size()) + " points");
  if (!(opt.max_edge > 0.0) || !std::isfinite(opt.max_edge)) throw InputError("mesh_polygon: max_edge must be positive");
  for (const Vec2& p : outline)
    if (!p.allFinite()) throw InputError("mesh_polygon: the outline has a non-finite point");
  CDT cdt;
  auto insert_chain = [&](const std::vector<Vec2>& pts, bool closed) {
    std::vector<CDT::Vertex_handle> vh;
    for (const Vec2& p : pts) {
      if (!p.allFinite()) throw InputError("mesh_polygon: a constraint has a non-finite point");
      vh.push_back(cdt.insert(K::Point_2(p.x(), p.y())));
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
  std::map<CDT::Vertex_handle, int> index;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    Triangle t;
    for (int k = 0; k < 3; ++k) {
      const auto v = f->vertex(k);
      auto [it, inserted] = index.try_emplace(v, static_cast<int>(out.points.size()));
      if (inserted) out.points.emplace_back(v->point().x(), v->point().y());
      t[k] = it->second;
    }
    out.triangles.push_back(t);
  }
  return out;
}

}  // namespace anthesis::core
