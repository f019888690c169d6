#pragma once
/// Pairs of intersecting triangles of a triangle soup (CGAL box intersection, exact predicates).
#include <cstddef>
#include <utility>
#include <vector>

#include "core/mesh.h"

namespace anthesis::core {

/// Pairs of triangles that intersect other than in their shared vertices or edge. Degenerate
/// triangles are skipped. Returns at most `limit` pairs, sorted (when there are more, which
/// ones is not fixed: the search runs in parallel).
std::vector<std::pair<int, int>> self_intersecting_pairs(const TriangleMesh& mesh, size_t limit = 1000000);
/// The same, only for pairs with a triangle in `only` (all pairs when it is empty).
std::vector<std::pair<int, int>> self_intersecting_pairs_of(const TriangleMesh& mesh, const std::vector<int>& only,
                                                            size_t limit = 1000000);

/// True when a triangle of `a` crosses a triangle of `b` (the meshes' own crossings do not count).
bool meshes_intersect(const TriangleMesh& a, const TriangleMesh& b);

}  // namespace anthesis::core
