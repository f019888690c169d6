#pragma once
/// Topology and watertightness of a triangle mesh: what a 3D printer and a solid modeller ask.
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/self_intersection.h"

namespace anthesis::eval {

struct TopologyOptions {
  bool weld = true;                 ///< merge vertices at identical positions first (UV seams are not edges)
  bool self_intersections = true;   ///< run the (slower) self-intersection test
};

struct TopologyReport {
  int vertices = 0;              ///< after welding, counting only used vertices
  int edges = 0;
  int faces = 0;
  int components = 0;            ///< connected by shared edges or vertices
  int boundary_edges = 0;
  int boundary_loops = 0;
  int non_manifold_edges = 0;    ///< used by more than two triangles
  int non_manifold_vertices = 0; ///< whose triangles form more than one fan
  int misoriented_edges = 0;     ///< two triangles traverse the edge in the same direction
  int degenerate_faces = 0;      ///< zero area or repeated vertex
  int self_intersections = -1;   ///< intersecting triangle pairs, -1 when not tested
  int euler_characteristic = 0;  ///< V - E + F
  double area = 0.0;             ///< m^2
  double volume = 0.0;           ///< m^3, signed; meaningful when closed

  bool closed() const { return boundary_edges == 0 && faces > 0; }
  bool edge_manifold() const { return non_manifold_edges == 0; }
  bool vertex_manifold() const { return non_manifold_vertices == 0; }
  bool oriented() const { return misoriented_edges == 0; }
  /// A printable solid: closed, manifold, oriented, no self-intersections, positive volume.
  bool is_solid() const;
  /// One line a problem, e.g. "not closed: 1 boundary loop (4 boundary edges)".
  std::vector<std::string> problems(bool as_solid) const;
  std::string to_json() const;
  std::string to_text() const;
};

TopologyReport analyze_topology(const core::TriangleMesh& mesh, const TopologyOptions& opt = {});

/// Pairs of triangles that intersect other than in their shared vertices or edge (exact
/// predicates, CGAL); see core::self_intersecting_pairs.
using core::self_intersecting_pairs;

}  // namespace anthesis::eval
