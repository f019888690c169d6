#include "core/mesh_edges.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>
#include <utility>

#include "core/error.h"
#include "core/graph.h"

namespace anthesis::core {

std::vector<Edge> mesh_edges(const TriangleMesh& mesh) {
  // Half-edges sorted by one 64-bit key of their undirected edge (a pair compared as two ints
  // sorted a third slower).
  struct Half {
    uint64_t key;
    int a, face;
  };
  std::vector<Half> halves;
  halves.reserve(mesh.triangles.size() * 3);
  for (int f = 0; f < mesh.triangle_count(); ++f) {
    const Triangle& t = mesh.triangles[f];
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      const auto lo = static_cast<uint32_t>(std::min(a, b)), hi = static_cast<uint32_t>(std::max(a, b));
      halves.push_back({static_cast<uint64_t>(lo) << 32 | hi, a, f});
    }
  }
  std::sort(halves.begin(), halves.end(),
            [](const Half& x, const Half& y) { return x.key < y.key || (x.key == y.key && x.face < y.face); });
  std::vector<Edge> edges;
  edges.reserve(halves.size() / 2 + 1);
  for (size_t i = 0; i < halves.size();) {
    const uint64_t k = halves[i].key;
    Edge e;
    e.a = static_cast<int>(k >> 32);
    e.b = static_cast<int>(k & 0xffffffffu);
    size_t j = i;
    for (; j < halves.size() && halves[j].key == k; ++j) {
      e.faces.push_back(halves[j].face);
      if (halves[j].a == e.a)
        ++e.forward_uses;
      else
        ++e.backward_uses;
    }
    edges.push_back(std::move(e));
    i = j;
  }
  return edges;
}

std::vector<bool> boundary_vertices(const std::vector<Triangle>& triangles, size_t vertex_count) {
  std::vector<uint64_t> keys;
  keys.reserve(triangles.size() * 3);
  for (const Triangle& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<uint32_t>(std::min(t[k], t[(k + 1) % 3])), b = static_cast<uint32_t>(std::max(t[k], t[(k + 1) % 3]));
      keys.push_back(static_cast<uint64_t>(a) << 32 | b);
    }
  std::sort(keys.begin(), keys.end());
  std::vector<bool> on(vertex_count, false);
  for (size_t i = 0; i < keys.size();) {
    size_t j = i + 1;
    while (j < keys.size() && keys[j] == keys[i]) ++j;
    if (j - i == 1) {
      const size_t a = keys[i] >> 32, b = keys[i] & 0xffffffffu;
      if (a < vertex_count) on[a] = true;
      if (b < vertex_count) on[b] = true;
    }
    i = j;
  }
  return on;
}

EdgePaths shortest_edge_paths(const std::vector<Triangle>& triangles, size_t n, const std::vector<int>& sources,
                              const std::function<double(int, int)>& length) {
  if (n > static_cast<size_t>(std::numeric_limits<int>::max()))
    throw InputError("shortest_edge_paths vertex_count = " + std::to_string(n) + " is beyond the int range");
  // Each triangle's edges k -> k + 1 in turn, both ways, the adjacency this function always had.
  // Callers' outputs are compared byte for byte; what fixes `previous` among equal paths is the
  // queue's (distance, index) order and the strict improvement that dijkstra() keeps.
  std::vector<std::pair<int, int>> edges;
  edges.reserve(triangles.size() * 3);
  for (const Triangle& t : triangles)
    for (int k = 0; k < 3; ++k) edges.emplace_back(t[k], t[(k + 1) % 3]);
  const CsrGraph graph = csr_graph(static_cast<int>(n), edges, Direction::undirected);
  std::vector<int> inside;  // sources outside the mesh are skipped, as they always were
  inside.reserve(sources.size());
  for (int s : sources)
    if (s >= 0 && static_cast<size_t>(s) < n) inside.push_back(s);
  ShortestPaths p = dijkstra(graph, inside, length);
  EdgePaths r;
  r.distance = std::move(p.distance);
  r.previous = std::move(p.previous);
  return r;
}

std::vector<TriangleMesh> split_components(const TriangleMesh& mesh) {
  std::vector<int> parent(mesh.positions.size());
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const Triangle& t : mesh.triangles)
    for (int k = 1; k < 3; ++k) parent[find(t[k])] = find(t[0]);
  std::unordered_map<int, size_t> which;
  std::vector<TriangleMesh> out;
  std::vector<int> local(mesh.positions.size(), -1);
  for (const Triangle& t : mesh.triangles) {
    const int root = find(t[0]);
    auto [it, fresh] = which.try_emplace(root, out.size());
    if (fresh) out.emplace_back();
    TriangleMesh& m = out[it->second];
    Triangle lt{};
    for (int k = 0; k < 3; ++k) {
      int& l = local[t[k]];
      if (l < 0) {
        l = m.vertex_count();
        m.positions.push_back(mesh.positions[t[k]]);
        if (mesh.has_normals()) m.normals.push_back(mesh.normals[t[k]]);
        if (mesh.has_uvs()) m.uvs.push_back(mesh.uvs[t[k]]);
        if (mesh.has_colors()) m.colors.push_back(mesh.colors[t[k]]);
      }
      lt[k] = l;
    }
    m.triangles.push_back(lt);
  }
  return out;
}

std::vector<std::vector<int>> boundary_loops(const TriangleMesh& mesh) {
  // Directed boundary half-edges in the winding of their one triangle.
  std::unordered_multimap<int, int> next;
  for (const Edge& e : mesh_edges(mesh)) {
    if (!e.is_boundary()) continue;
    if (e.forward_uses == 1)
      next.emplace(e.a, e.b);
    else
      next.emplace(e.b, e.a);
  }
  std::vector<std::vector<int>> loops;
  while (!next.empty()) {
    auto it = next.begin();
    const int start = it->first;
    std::vector<int> loop{start};
    int cur = it->second;
    next.erase(it);
    while (cur != start) {
      loop.push_back(cur);
      auto nx = next.find(cur);
      if (nx == next.end()) break;  // open chain at a non-manifold vertex
      cur = nx->second;
      next.erase(nx);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

std::vector<std::vector<int>> vertex_faces(const TriangleMesh& mesh) {
  std::vector<std::vector<int>> vf(mesh.positions.size());
  for (int f = 0; f < mesh.triangle_count(); ++f)
    for (int v : mesh.triangles[f]) vf[v].push_back(f);
  return vf;
}

}  // namespace anthesis::core
