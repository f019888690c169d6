#pragma once
/// Exact mesh booleans of closed triangle meshes (CGAL's corefinement); CGAL stays inside
/// boolean.cpp.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace anthesis::solid {

/// Whether `mesh` can be an operand of an exact union: a closed, combinatorially manifold
/// surface without self-intersections that bounds a volume. `why` names the first failure.
bool is_boolean_operand(const core::TriangleMesh& mesh, std::string* why = nullptr);

/// The spacing of the grid on which exact unions of parts within `box` run fastest: float32's
/// step at the largest coordinate's magnitude, a power of two between 2^-24 and 2^-23 of it
/// (1.5e-5 mm when that is 128-256 mm). CGAL evaluates in rationals every orientation test its
/// interval filter cannot decide, and those of the crossing points on a cut triangle's edges
/// are degenerate by construction; a double is a 53-bit integer over its own power of two, a
/// grid coordinate an integer of 24 bits at most over one shared power of two, so each product
/// is half as long and the gcds that reduce it are cheaper.
double operand_grid(const core::Bounds& box);

/// Rounds every coordinate of `mesh` to the nearest multiple of `grid` (see operand_grid).
void snap_to_grid(core::TriangleMesh& mesh, double grid);

/// The mesh with its degenerate triangles removed (CGAL's edge collapses and flips), if that
/// keeps its box and volume. It may then cross itself: a flip can fold a triangle through a
/// neighbour.
std::optional<core::TriangleMesh> remove_degenerate(const core::TriangleMesh& mesh);

/// The mesh with its degenerate triangles removed (remove_degenerate), if it is then an operand.
std::optional<core::TriangleMesh> repair_operand(const core::TriangleMesh& mesh);

/// The union of two operands by corefinement, or nothing when CGAL cannot form it as a
/// manifold or an input is not closed and manifold. Inputs are not tested for
/// self-intersections here (is_boolean_operand does that, once, on the leaves). The result is
/// the same from run to run: coordinates rounded to 2^-36 of the power of two above the largest
/// one's magnitude (corners on operand_grid's grid stay), corners sorted by coordinates and
/// triangles by corners; so are the unions below.
std::optional<core::TriangleMesh> exact_union(const core::TriangleMesh& a, const core::TriangleMesh& b);

/// The union of many operands as a balanced tree of pairwise unions; two parts whose boxes do
/// not overlap are joined by concatenation (their union is both). Nothing when a step fails.
std::optional<core::TriangleMesh> exact_union_all(std::vector<core::TriangleMesh> parts);

/// The same, hierarchically: parts with the same group id >= 0 (one flower) are united first;
/// groups whose parts do not meet (no surfaces cross, no part's box holds another's) are then
/// concatenated into layers, and the layers united with the parts of no group (stems, struts).
/// `groups` has one id a part, or is shorter (the rest are -1).
std::optional<core::TriangleMesh> exact_union_grouped(std::vector<core::TriangleMesh> parts, const std::vector<int>& groups);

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

/// True when the two solids share a point: their surfaces cross, or one lies inside the other.
bool solids_touch(const core::TriangleMesh& a, const core::TriangleMesh& b);

/// The point of `mesh`'s surface nearest to `p` (an AABB tree query).
core::Vec3 closest_point(const core::TriangleMesh& mesh, const core::Vec3& p);
/// The same for many points, with one tree.
std::vector<core::Vec3> closest_points(const core::TriangleMesh& mesh, const std::vector<core::Vec3>& points);

}  // namespace anthesis::solid
