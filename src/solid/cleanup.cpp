// Mesh cleanups with CGAL: degenerate faces, slivers, short edges, self-intersections and
// simplification, each refused when it does not keep the solid's box and volume.
#include "solid/cleanup.h"

#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Bounded_normal_change_filter.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Edge_length_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Edge_length_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Midpoint_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include "solid/boolean.h"
#include "solid/cgal_mesh.h"

namespace anthesis::solid {

using cgal::K;
using cgal::keeps_shape;
using cgal::measure;
using cgal::Measure;
using cgal::Mesh;
using cgal::boxes_overlap;
using cgal::from_surface_mesh;
using cgal::to_surface_mesh;
namespace PMP = CGAL::Polygon_mesh_processing;

namespace {
/// `sm` after a repair of `before`, if the repair kept its box and volume.
std::optional<core::TriangleMesh> if_kept(Mesh& sm, const core::TriangleMesh& before) {
  sm.collect_garbage();
  core::TriangleMesh out = from_surface_mesh(sm);
  if (!keeps_shape(before, out)) return std::nullopt;
  return out;
}
}  // namespace

std::optional<core::TriangleMesh> repair_operand(const core::TriangleMesh& mesh) {
  std::optional<core::TriangleMesh> out = remove_degenerate(mesh);
  if (!out || !is_boolean_operand(*out)) return std::nullopt;
  return out;
}

std::optional<core::TriangleMesh> remove_degenerate(const core::TriangleMesh& mesh) {
  Mesh sm;
  if (!to_surface_mesh(mesh, sm)) return std::nullopt;
  try {
    PMP::remove_degenerate_faces(sm);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  return if_kept(sm, mesh);
}

std::optional<core::TriangleMesh> remove_self_intersections(const core::TriangleMesh& mesh,
                                                            const std::vector<std::pair<int, int>>* crossing) {
  // A few crossings: the triangles whose boxes meet a crossing pair's box grown by the pair's
  // own size (a few rings around it), the repair's working range. Its search for crossings
  // then runs over those alone; the caller checks the whole result anyway.
  std::vector<Mesh::Face_index> near;
  if (crossing) {
    if (crossing->empty() || crossing->size() > kMaxLocalRepairPairs) return std::nullopt;
    auto box_of = [&](int t) {
      core::Bounds b;
      for (int v : mesh.triangles[static_cast<size_t>(t)]) b.add(mesh.positions[static_cast<size_t>(v)]);
      return b;
    };
    std::vector<core::Bounds> regions;
    for (const auto& [a, b] : *crossing) {
      if (a < 0 || b < 0 || a >= mesh.triangle_count() || b >= mesh.triangle_count()) return std::nullopt;
      core::Bounds r = box_of(a);
      r.add(box_of(b));
      const core::Vec3 grow = r.extent();
      r.min -= grow;
      r.max += grow;
      regions.push_back(r);
    }
    for (int t = 0; t < mesh.triangle_count(); ++t) {
      const core::Bounds b = box_of(t);
      if (std::any_of(regions.begin(), regions.end(), [&](const core::Bounds& r) { return boxes_overlap(b, r); }))
        near.push_back(Mesh::Face_index(static_cast<Mesh::size_type>(t)));  // faces are added in the mesh's order
    }
  }
  Mesh sm;
  if (!to_surface_mesh(mesh, sm)) return std::nullopt;
  try {
    if (!(crossing ? PMP::experimental::remove_self_intersections(near, sm) : PMP::experimental::remove_self_intersections(sm)))
      return std::nullopt;
  } catch (const std::exception&) {
    return std::nullopt;
  }
  return if_kept(sm, mesh);
}

namespace {
/// CGAL's almost-degenerate face removal on `sm` (see remove_slivers); false when it threw.
bool remove_slivers_in(Mesh& sm, double max_collapse) {
  try {
    PMP::experimental::remove_almost_degenerate_faces(sm, std::cos(179.0 * CGAL_PI / 180.0), 1000.0, max_collapse);
  } catch (const std::exception&) {
    return false;
  }
  sm.collect_garbage();
  return true;
}

/// CGAL's edge collapses of every edge of `sm` shorter than `min_edge` (see collapse_short_edges).
void collapse_short_edges_in(Mesh& sm, double min_edge) {
  namespace SMS = CGAL::Surface_mesh_simplification;
  SMS::Edge_length_stop_predicate<double> stop(min_edge);
  SMS::edge_collapse(sm, stop, CGAL::parameters::get_cost(SMS::Edge_length_cost<Mesh>()).get_placement(SMS::Midpoint_placement<Mesh>()));
  sm.collect_garbage();
}
}  // namespace

core::TriangleMesh remove_slivers(const core::TriangleMesh& mesh, double max_collapse) {
  Mesh sm;
  if (!to_surface_mesh(mesh, sm) || !remove_slivers_in(sm, max_collapse)) return mesh;
  return keeps_shape(measure(mesh), measure(sm)) ? from_surface_mesh(sm) : mesh;
}

core::TriangleMesh collapse_short_edges(const core::TriangleMesh& mesh, double min_edge) {
  Mesh sm;
  if (!to_surface_mesh(mesh, sm)) return mesh;
  collapse_short_edges_in(sm, min_edge);
  return keeps_shape(measure(mesh), measure(sm)) ? from_surface_mesh(sm) : mesh;
}

core::TriangleMesh tidy_for_float32(const core::TriangleMesh& mesh, double min_edge, double max_collapse) {
  Mesh sm;
  if (!to_surface_mesh(mesh, sm)) return mesh;
  const Measure before = measure(sm);
  collapse_short_edges_in(sm, min_edge);
  const Measure collapsed = measure(sm);
  // A step that does not keep the shape is left out, as the two functions alone leave it; the
  // rare ways back convert the mesh again.
  if (!keeps_shape(before, collapsed)) return remove_slivers(mesh, max_collapse);
  if (!remove_slivers_in(sm, max_collapse) || !keeps_shape(collapsed, measure(sm))) return collapse_short_edges(mesh, min_edge);
  return from_surface_mesh(sm);
}

std::optional<core::TriangleMesh> simplify_closed(const core::TriangleMesh& mesh, size_t target) {
  Mesh sm;
  if (!to_surface_mesh(mesh, sm) || !CGAL::is_closed(sm)) return std::nullopt;
  if (sm.number_of_faces() <= target) return mesh;
  namespace SMS = CGAL::Surface_mesh_simplification;
  // A closed triangle mesh has 3/2 edges a face; each collapse removes two faces.
  SMS::Count_stop_predicate<Mesh> stop(3 * target / 2);
  SMS::GarlandHeckbert_plane_policies<Mesh, K> quadrics(sm);
  SMS::Bounded_normal_change_filter<> no_flips;
  try {
    SMS::edge_collapse(sm, stop, CGAL::parameters::get_cost(quadrics.get_cost()).get_placement(quadrics.get_placement()).filter(no_flips));
  } catch (const std::exception&) {
    return std::nullopt;
  }
  sm.collect_garbage();
  return from_surface_mesh(sm);
}

}  // namespace anthesis::solid
