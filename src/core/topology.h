#pragma once
/// Topology and watertightness of a triangle mesh: what a 3D printer and a solid modeller ask.
#include <cstdint>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/self_intersection.h"

namespace anthesis::core {

/// What keeps a mesh from being a printable solid, one bit a kind: callers choose a repair by
/// these bits, never by the words of TopologyReport::problems().
enum class Problem : uint32_t {
  Empty = 1u << 0,              ///< no triangles
  NotClosed = 1u << 1,          ///< boundary edges
  NonManifoldEdge = 1u << 2,    ///< an edge of more than two triangles
  NonManifoldVertex = 1u << 3,  ///< a vertex where separate fans meet
  Misoriented = 1u << 4,        ///< an edge traversed twice the same way
  SelfIntersecting = 1u << 5,   ///< triangles that cross
  Degenerate = 1u << 6,         ///< triangles of zero area
  InsideOut = 1u << 7,          ///< closed, manifold and oriented, but not of positive volume
  Components = 1u << 8,         ///< more than one connected piece (for callers that want one)
};

/// A set of Problem bits.
class Problems {
 public:
  constexpr Problems() = default;
  constexpr Problems(Problem p) : bits_(static_cast<uint32_t>(p)) {}  // NOLINT: a bit is a set
  constexpr bool none() const { return bits_ == 0; }
  constexpr bool has(Problem p) const { return (bits_ & static_cast<uint32_t>(p)) != 0; }
  /// True when every problem in the set is `p` (and there is one).
  constexpr bool only(Problem p) const { return bits_ == static_cast<uint32_t>(p); }
  constexpr Problems& operator|=(Problems o) {
    bits_ |= o.bits_;
    return *this;
  }
  constexpr Problems operator|(Problems o) const { return Problems(*this) |= o; }
  constexpr Problems without(Problem p) const {
    Problems r = *this;
    r.bits_ &= ~static_cast<uint32_t>(p);
    return r;
  }
  constexpr bool operator==(const Problems&) const = default;

 private:
  uint32_t bits_ = 0;
};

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
  /// The problems as bits; `as_solid` adds InsideOut.
  Problems problem_set(bool as_solid) const;
  /// One line a problem, e.g. "not closed: 1 boundary loop (4 boundary edges)", in the order
  /// of Problem's bits but for self-intersections before degenerate triangles.
  std::vector<std::string> problems(bool as_solid) const;
  std::string to_json() const;
  std::string to_text() const;
};

TopologyReport analyze_topology(const TriangleMesh& mesh, const TopologyOptions& opt = {});

}  // namespace anthesis::core
