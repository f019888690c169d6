#pragma once
/// Exact mesh booleans of closed triangle meshes (CGAL's corefinement); CGAL stays inside
/// boolean.cpp. The cleanups that make a mesh an operand again are in cleanup.h.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/topology.h"

namespace anthesis::solid {

/// What keeps `mesh` from being an operand of an exact union (a closed, combinatorially
/// manifold surface without degenerate triangles or self-intersections that bounds a volume):
/// the first problem found, in that order (NonManifoldEdge for any non-manifold surface,
/// InsideOut for one that bounds no volume); none for an operand.
core::Problems operand_problems(const core::TriangleMesh& mesh);
/// The words for operand_problems' answer ("self-intersecting", ...).
std::string operand_problem_text(core::Problems p);
/// operand_problems(mesh).none(); `why` gets the words for the problem.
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

/// True when the two solids share a point: their surfaces cross, or one lies inside the other.
bool solids_touch(const core::TriangleMesh& a, const core::TriangleMesh& b);

}  // namespace anthesis::solid
