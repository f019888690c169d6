#pragma once
/// Levels of detail for real-time engines (issue 26): a flower as a chain of coarser meshes
/// ending in an impostor, and a garden whose instances each take the level their size on
/// screen at a camera calls for, within a triangle budget.
#include <cstdint>
#include <string>
#include <vector>

#include "core/types.h"
#include "flower/scene.h"
#include "procedural/impostor.h"

namespace anthesis::procedural {

struct LevelOptions {
  /// Triangles of each simplified level over the full flower's (decreasing, in (0, 1)); the
  /// full flower is level 0.
  std::vector<double> ratios = {0.25, 0.0625};
  bool impostor = true;  ///< the last level is an impostor (impostor.h)
  ImpostorOptions impostor_options = {};
  /// Each level is chosen while the flower's bounding sphere spans at least this fraction of
  /// the screen's height (one a level after the full one: the simplified levels, then the
  /// impostor); below the last, the coarsest level.
  std::vector<double> coverage = {0.25, 0.08, 0.025};
};

/// A flower's levels: the full plant, one plant a ratio (meshoptimizer's simplification with
/// open borders kept, morph targets following, every texture halved a level), then the
/// impostor; named "name", "name.lod1", ..., "name.impostor". Throws InputError on bad options.
std::vector<flower::Plant> level_chain(const flower::Plant& plant, const LevelOptions& opt = {});

/// A perspective camera looking from `eye` at `target` (+Y up), as a game's player would.
struct ViewCamera {
  core::Vec3 eye = core::Vec3(0, 1.7, 3);
  core::Vec3 target = core::Vec3::Zero();
  double fov = 50.0;          ///< vertical field of view, degrees
  double aspect = 16.0 / 9.0; ///< width over height
};

/// A person standing 1.7 m tall a little beyond the garden's +Z edge, looking at its centre.
ViewCamera default_garden_camera(const flower::Scene& garden);

/// What a garden with levels draws at its camera.
struct LevelReport {
  int64_t triangles = 0;          ///< every instance at its level (what the file holds for an engine to draw)
  int64_t triangles_in_view = 0;  ///< of the instances whose bounding sphere meets the view
  int64_t full_triangles = 0;     ///< the same garden at full detail
  int draw_calls = 0;             ///< primitives (a material each) of the prototype levels used, one call each instanced
  std::vector<int> instances_per_level;  ///< level 0 (full) first; prototypes without levels count as full
  double coverage_scale = 1.0;    ///< the switching coverages were multiplied by this to meet the budget
};

/// The garden with each flower prototype replaced by its level chain and each instance moved
/// to the level its screen coverage at `camera` calls for; instances out of view take the
/// coarsest. With `budget_triangles` > 0 the switching coverages are scaled up (levels
/// coarsened) until the garden's triangles are at most the budget; InputError when even every
/// flower at its coarsest level exceeds it. With `max_draw_calls` > 0, whole groups of a
/// flower's instances at one level then move a level coarser, the smallest first and into a
/// level of that flower already drawn where there is one, until the levels in use have at most
/// that many primitives (a draw call each, instanced), or every flower is at its coarsest.
/// Levels no instance uses are left out. Prototypes of fewer than 64 triangles (the ground)
/// keep one level.
flower::Scene garden_levels(const flower::Scene& garden, const LevelOptions& opt, const ViewCamera& camera,
                            int64_t budget_triangles = 0, int max_draw_calls = 0, LevelReport* report = nullptr);

}  // namespace anthesis::procedural
