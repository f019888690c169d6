#pragma once
/// Edge and boundary queries on a TriangleMesh (by vertex index, not by position).
#include <functional>
#include <vector>

#include "core/mesh.h"

namespace anthesis::core {

/// One undirected edge (a < b) and the triangles that use it.
struct Edge {
  int a = 0;
  int b = 0;
  std::vector<int> faces;       ///< triangles using the edge
  int forward_uses = 0;         ///< times it is traversed a -> b by a triangle
  int backward_uses = 0;        ///< times it is traversed b -> a
  bool is_boundary() const { return faces.size() == 1; }
  bool is_manifold() const { return faces.size() <= 2; }
};

/// All undirected edges of the mesh, sorted by (a, b).
std::vector<Edge> mesh_edges(const TriangleMesh& mesh);
/// For each of `vertex_count` vertices, whether it lies on an edge used by one triangle only
/// (the cheap question of mesh_edges, without building the edge list).
std::vector<bool> boundary_vertices(const std::vector<Triangle>& triangles, size_t vertex_count);
/// Shortest paths along the edges of a triangle mesh from a set of sources (Dijkstra).
struct EdgePaths {
  std::vector<double> distance;  ///< infinity where no source is reached
  std::vector<int> previous;     ///< the vertex before each on its shortest path; -1 at sources
};
/// `length(a, b)` gives the length of edge a-b (so 2D and 3D meshes share the search).
EdgePaths shortest_edge_paths(const std::vector<Triangle>& triangles, size_t vertex_count, const std::vector<int>& sources,
                              const std::function<double(int, int)>& length);

/// The mesh split into its connected components (triangles joined by shared vertices), each
/// with only its own vertices, in the order of their first triangle. Attributes are kept.
std::vector<TriangleMesh> split_components(const TriangleMesh& mesh);

/// Boundary loops as vertex cycles (each edge used by exactly one triangle), following the
/// triangles' winding. Non-manifold boundary vertices may split a loop; every boundary edge
/// appears in exactly one returned loop.
std::vector<std::vector<int>> boundary_loops(const TriangleMesh& mesh);

/// For each vertex, the triangles that use it.
std::vector<std::vector<int>> vertex_faces(const TriangleMesh& mesh);

}  // namespace anthesis::core
