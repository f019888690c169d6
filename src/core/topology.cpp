#include "core/topology.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "core/mesh_edges.h"

namespace anthesis::core {

namespace {
struct UnionFind {
  std::vector<int> p;
  explicit UnionFind(size_t n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  int find(int x) {
    while (p[x] != x) x = p[x] = p[p[x]];
    return x;
  }
  void unite(int a, int b) { p[find(a)] = find(b); }
};
}  // namespace

TopologyReport analyze_topology(const TriangleMesh& input, const TopologyOptions& opt) {
  TriangleMesh mesh = input;
  if (opt.weld) mesh.weld_exact();
  mesh.remove_unused_vertices();
  TopologyReport r;
  r.vertices = mesh.vertex_count();
  r.faces = mesh.triangle_count();
  for (int t = 0; t < r.faces; ++t) {
    const auto& f = mesh.triangles[t];
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2] || mesh.triangle_area(t) <= 0.0) ++r.degenerate_faces;
  }
  const std::vector<Edge> edges = mesh_edges(mesh);
  r.edges = static_cast<int>(edges.size());
  for (const Edge& e : edges) {
    if (e.faces.size() == 1) ++r.boundary_edges;
    if (e.faces.size() > 2) ++r.non_manifold_edges;
    if (e.faces.size() == 2 && (e.forward_uses != 1 || e.backward_uses != 1)) ++r.misoriented_edges;
  }
  // Tracing the loops costs as much as finding the edges: only when there are any.
  r.boundary_loops = r.boundary_edges > 0 ? static_cast<int>(core::boundary_loops(mesh).size()) : 0;
  r.euler_characteristic = r.vertices - r.edges + r.faces;

  UnionFind comp(mesh.positions.size());
  for (const auto& f : mesh.triangles) {
    comp.unite(f[0], f[1]);
    comp.unite(f[1], f[2]);
  }
  for (int v = 0; v < r.vertices; ++v) r.components += comp.find(v) == v;

  // A vertex is manifold when its triangles form one fan: connected through edges at v.
  const auto vf = core::vertex_faces(mesh);
  for (int v = 0; v < r.vertices; ++v) {
    const auto& faces = vf[v];
    if (faces.size() <= 1) continue;
    UnionFind fan(faces.size());
    // Two triangles around v are adjacent if they share another vertex besides v.
    for (size_t i = 0; i < faces.size(); ++i)
      for (size_t j = i + 1; j < faces.size(); ++j) {
        int shared = 0;
        for (int a : mesh.triangles[faces[i]])
          for (int b : mesh.triangles[faces[j]])
            if (a == b && a != v) ++shared;
        if (shared) fan.unite(static_cast<int>(i), static_cast<int>(j));
      }
    int fans = 0;
    for (size_t i = 0; i < faces.size(); ++i) fans += fan.find(static_cast<int>(i)) == static_cast<int>(i);
    if (fans > 1) ++r.non_manifold_vertices;
  }
  r.area = mesh.area();
  r.volume = mesh.volume();
  if (opt.self_intersections) r.self_intersections = static_cast<int>(self_intersecting_pairs(mesh).size());
  return r;
}

bool TopologyReport::is_solid() const { return problem_set(true).none(); }

Problems TopologyReport::problem_set(bool as_solid) const {
  Problems p;
  if (faces == 0) p |= Problem::Empty;
  if (boundary_edges > 0) p |= Problem::NotClosed;
  if (non_manifold_edges > 0) p |= Problem::NonManifoldEdge;
  if (non_manifold_vertices > 0) p |= Problem::NonManifoldVertex;
  if (misoriented_edges > 0) p |= Problem::Misoriented;
  if (self_intersections > 0) p |= Problem::SelfIntersecting;
  if (degenerate_faces > 0) p |= Problem::Degenerate;
  if (as_solid && closed() && edge_manifold() && oriented() && !(volume > 0.0)) p |= Problem::InsideOut;
  return p;
}

std::vector<std::string> TopologyReport::problems(bool as_solid) const {
  std::vector<std::string> p;
  if (faces == 0) p.push_back("empty: no triangles");
  if (boundary_edges > 0)
    p.push_back("not closed: " + std::to_string(boundary_loops) + " boundary loop" + (boundary_loops == 1 ? "" : "s") +
                " (" + std::to_string(boundary_edges) + " boundary edges)");
  if (non_manifold_edges > 0)
    p.push_back("not edge-manifold: " + std::to_string(non_manifold_edges) + " edges used by more than two triangles");
  if (non_manifold_vertices > 0)
    p.push_back("not vertex-manifold: " + std::to_string(non_manifold_vertices) + " vertices where separate fans meet");
  if (misoriented_edges > 0)
    p.push_back("inconsistent orientation: " + std::to_string(misoriented_edges) + " edges traversed twice the same way");
  if (self_intersections > 0)
    p.push_back("self-intersecting: " + std::to_string(self_intersections) + " pairs of triangles cross");
  if (degenerate_faces > 0) p.push_back("degenerate: " + std::to_string(degenerate_faces) + " triangles of zero area");
  if (as_solid && closed() && edge_manifold() && oriented() && !(volume > 0.0))
    p.push_back("inside out: the enclosed volume is not positive (" + std::to_string(volume) + " m^3)");
  return p;
}

std::string TopologyReport::to_json() const {
  nlohmann::ordered_json j = {{"vertices", vertices},
                              {"edges", edges},
                              {"faces", faces},
                              {"components", components},
                              {"boundary_edges", boundary_edges},
                              {"boundary_loops", boundary_loops},
                              {"non_manifold_edges", non_manifold_edges},
                              {"non_manifold_vertices", non_manifold_vertices},
                              {"misoriented_edges", misoriented_edges},
                              {"degenerate_faces", degenerate_faces},
                              {"self_intersections", self_intersections},
                              {"euler_characteristic", euler_characteristic},
                              {"closed", closed()},
                              {"edge_manifold", edge_manifold()},
                              {"vertex_manifold", vertex_manifold()},
                              {"oriented", oriented()},
                              {"area", area},
                              {"volume", volume},
                              {"solid", is_solid()},
                              {"problems", problems(true)}};
  return j.dump(2) + "\n";
}

std::string TopologyReport::to_text() const {
  std::ostringstream o;
  auto yes = [](bool b) { return b ? "yes" : "no"; };
  o << "vertices " << vertices << ", edges " << edges << ", faces " << faces << ", euler characteristic "
    << euler_characteristic << "\n";
  o << "components " << components << ", boundary loops " << boundary_loops << " (" << boundary_edges << " edges)\n";
  o << "closed " << yes(closed()) << ", edge-manifold " << yes(edge_manifold()) << ", vertex-manifold "
    << yes(vertex_manifold()) << ", oriented " << yes(oriented()) << ", self-intersections "
    << (self_intersections < 0 ? std::string("not tested") : std::to_string(self_intersections)) << "\n";
  o << "area " << area << " m^2, volume " << volume << " m^3\n";
  o << "solid " << yes(is_solid()) << "\n";
  for (const std::string& p : problems(true)) o << "  " << p << "\n";
  return o.str();
}

}  // namespace anthesis::core
