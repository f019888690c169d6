#pragma once
/// Any plant into ONE printable solid (paper 002, "Forming a solid shape"): sheets inflated
/// (Fig. 8), tubes capped and thickened, every organ united with its parent (stems into stems,
/// filaments into anthers, organs into the receptacle) by exact booleans, with a volumetric
/// union where the exact path cannot finish.
#include <string>

#include "core/mesh.h"
#include "core/options.h"
#include "core/progress.h"
#include "core/topology.h"
#include "flower/plant.h"

namespace anthesis::solid {

/// Ranges are in solid_option_table().
struct SolidOptions {
  double scale = 1.0;          ///< print scale: 1 prints the plant life size
  double min_thickness = 0.8;  ///< mm at print scale: thinnest wall, filament and petal rim
  double inflation = 1.0;      ///< the r of Fig. 8
  bool volumetric_fallback = true;  ///< false: a plant the exact path cannot unite fails
  bool force_volumetric = false;    ///< the level-set union only
  double voxel = 0.0;  ///< mm for the volumetric path; 0: a third of min_thickness, coarser if the grid would pass 2000 voxels a side
  /// mm: the volumetric path's surface is simplified while it stays within this of the level
  /// set's (every vertex of either within this of the other); < 0: half a voxel, 0: not simplified.
  double simplify_tolerance = -1.0;
  core::ProgressFn progress = {};  ///< told the fraction done; returning false cancels (core::Cancelled)
};

/// Every number and flag of SolidOptions with its range, unit and help.
const core::OptionTable<SolidOptions>& solid_option_table();

struct SolidResult {
  core::TriangleMesh mesh;  ///< millimetres at print scale, outward oriented
  std::string method;       ///< "exact" or "volumetric"
  int parts = 0;            ///< closed parts united (organ pieces and connectors)
  int connectors = 0;       ///< struts added where an organ did not touch its parent
  int contacts = 0;         ///< point contacts joined by a small ball
  int repaired = 0;         ///< parts cleaned (degenerate triangles) or remeshed before the union
  int dropped = 0;            ///< level-set crumbs under a wall's cube, dropped (volumetric path)
  int volumetric_organs = 0;  ///< organs of many pieces (florets) united as a level set first
  std::string fallback_reason;  ///< why the exact path was left, when it was
  /// What the joins added (struts and contact balls), mm: the merge seams a comparison with
  /// the source organs leaves out.
  core::TriangleMesh joins;
  double voxel = 0.0;           ///< mm, when volumetric
  int unsimplified_triangles = 0;  ///< the volumetric surface's triangles before simplification (0: not simplified)
  double simplified_within = 0.0;  ///< mm: the largest distance of a vertex of either surface from the other, when simplified
  /// Empty for a solid; else why neither path gave one (the mesh is then not a solid).
  std::string failure;
  core::Problems problems;      ///< what the final check found in `mesh` (none for a solid)
  bool ok() const { return failure.empty(); }
};

/// Throws InputError on an empty plant or options out of range (solid_option_table), and
/// core::Cancelled when the progress callback asks to stop. The result is checked (closed,
/// manifold, oriented, no self-intersection, one component, positive volume); a plant neither
/// path can make such a solid of is a result too: `failure` names the problems.
SolidResult make_solid(const flower::Plant& plant, const SolidOptions& opt = {});

/// Caps every boundary loop of `mesh` with a fan about the loop's centroid (tube ends).
core::TriangleMesh cap_holes(const core::TriangleMesh& mesh);

}  // namespace anthesis::solid
