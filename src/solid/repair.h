#pragma once
// Private to src/solid: the checks a printed solid must pass and the ladder of repairs tried
// when a union fails them, chosen by the problem bits the checks return.
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/mesh.h"
#include "core/topology.h"

namespace anthesis::solid::detail {

inline constexpr size_t kMaxCrossingPairs = 1000000;  ///< where the final check's search stops

/// The mesh without its inward-facing shells (voids the parts enclose, filled as a print wants).
core::TriangleMesh fill_voids(const core::TriangleMesh& m);
/// The mesh as STL and 3MF will hold it: voids filled, short edges collapsed, needles and caps
/// flipped or collapsed, positions rounded to float32; `diag` is the model's size.
core::TriangleMesh printable(const core::TriangleMesh& m, double diag);
/// The mesh without its components of less than `min_volume` (the largest always stays).
core::TriangleMesh drop_crumbs(const core::TriangleMesh& m, double min_volume, int& dropped);
/// A level set's surface simplified toward `target` triangles where that is an operand; else
/// the surface itself if it is one; else nothing.
std::optional<core::TriangleMesh> simplified_operand(core::TriangleMesh surface, double target);

/// What the final check found.
struct Check {
  core::Problems problems;                    ///< none: a printable solid in one piece
  std::string why;                            ///< the problems in words, "; " between them
  std::vector<std::pair<int, int>> crossing;  ///< every pair of crossing triangles
  bool crossing_of_input = false;             ///< no vertices were welded: the pairs hold for the mesh as given
  bool ok() const { return problems.none(); }
};

/// The checks a printer's solid must pass: closed, manifold, oriented, not crossing itself, of
/// positive volume, in one piece. With `crossing_free`, the caller has shown that no two
/// triangles cross, and the slow self-intersection search is left out unless welding changes
/// the mesh.
Check check_solid(const core::TriangleMesh& m, bool crossing_free = false);

/// Makes a rounded union an operand for a further union: degenerate triangles removed, then
/// crossings nudged apart or cut out and refilled, each mended mesh rounded and tested again.
/// False, with `reason` naming the union's own problem, when no step gives an operand.
bool mend_operand(core::TriangleMesh& m, double diag, std::string& reason);

/// The final check of a union and the repairs its problems call for; `m` holds the mended
/// mesh where one passed, and the check returned is of what `m` holds.
Check mend_solid(core::TriangleMesh& m, double diag);

}  // namespace anthesis::solid::detail
