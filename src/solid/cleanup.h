#pragma once
/// Cleanups of closed triangle meshes with CGAL (kept inside cleanup.cpp): degenerate faces,
/// slivers and short edges before float32 rounding, self-intersections, simplification. Each
/// returns nothing (or the mesh unchanged) when it cannot, or when its result would not keep
/// the mesh's box and volume.
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include "core/mesh.h"

namespace anthesis::solid {

/// The mesh with its degenerate triangles removed (CGAL's edge collapses and flips), if that
/// keeps its box and volume. It may then cross itself: a flip can fold a triangle through a
/// neighbour.
std::optional<core::TriangleMesh> remove_degenerate(const core::TriangleMesh& mesh);

/// The mesh with its degenerate triangles removed (remove_degenerate), if it is then an operand.
std::optional<core::TriangleMesh> repair_operand(const core::TriangleMesh& mesh);

/// Flips or collapses near-degenerate triangles (CGAL's almost-degenerate face removal): caps
/// with an angle over 179 degrees and needles whose longest edge is over 1000 times the
/// shortest, collapsing no edge longer than `max_collapse`. Rounding such triangles to float32
/// would make their corners collinear. Returns the mesh unchanged when CGAL cannot.
core::TriangleMesh remove_slivers(const core::TriangleMesh& mesh, double max_collapse);

/// Collapses every edge shorter than `min_edge`, shortest first, where the collapse keeps the
/// surface manifold (CGAL's edge-collapse simplification): the slivers a boolean leaves along
/// its intersection curves, which would fold when the vertices are rounded to the float32 of
/// STL and 3MF. Returns the mesh unchanged when it is not a manifold surface.
core::TriangleMesh collapse_short_edges(const core::TriangleMesh& mesh, double min_edge);

/// collapse_short_edges, then remove_slivers, on one conversion to CGAL's mesh (on the
/// panicle's 129k-triangle solid a conversion takes about 20 ms).
core::TriangleMesh tidy_for_float32(const core::TriangleMesh& mesh, double min_edge, double max_collapse);

/// The most crossing pairs remove_self_intersections repairs near them alone.
inline constexpr size_t kMaxLocalRepairPairs = 256;

/// The mesh with its crossing triangles cut out and the holes refilled and smoothed (CGAL's
/// experimental repair), for the crossings rounding to float32 can make where two surfaces
/// nearly touch; nothing when the repair fails. Given the crossing pairs (triangle indices of
/// `mesh`), the repair works only on the triangles near them, which on a large mesh is many
/// times faster than searching it all; CGAL then vouches for those triangles alone, so the
/// caller checks the result and may repair the whole mesh next. More than kMaxLocalRepairPairs
/// pairs are not a few crossings: they give nothing, and the caller repairs the whole mesh.
std::optional<core::TriangleMesh> remove_self_intersections(const core::TriangleMesh& mesh,
                                                            const std::vector<std::pair<int, int>>* crossing = nullptr);

/// A closed surface simplified toward `target` triangles by CGAL's edge collapses
/// (Garland-Heckbert quadrics; no collapse that turns a face over), which keep it closed and
/// manifold; it may still cross itself, so the caller tests it. Nothing when the mesh is not a
/// closed manifold surface.
std::optional<core::TriangleMesh> simplify_closed(const core::TriangleMesh& mesh, size_t target);

}  // namespace anthesis::solid
