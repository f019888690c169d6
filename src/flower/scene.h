#pragma once
/// Many plants placed in one scene, sharing what is equal: a garden of N flowers holds a few
/// prototype plants and N instances of them.
#include <string>
#include <vector>

#include "flower/plant.h"

namespace anthesis::flower {

struct Scene {
  struct Instance {
    int prototype = 0;          ///< index into prototypes
    core::Transform transform;  ///< prototype frame -> scene frame
    std::string name;           ///< "flower.12"
  };
  std::string name = "scene";
  std::vector<Plant> prototypes;
  std::vector<Instance> instances;

  /// Throws InputError on an instance of a missing prototype or an invalid prototype.
  void check() const;
  /// Every instance expanded into one plant (for previews of small scenes).
  Plant flatten() const;
};

/// The plant's organs with triangles, grouped by equal material in the order first met: a
/// scene writer merges each group into one primitive, which an engine draws in one call.
std::vector<std::vector<int>> organs_by_material(const Plant& plant);

/// A coarser copy of the plant: every organ mesh simplified to `ratio` of its triangles
/// (meshoptimizer; outlines simplified along themselves; morph targets follow the kept
/// vertices). Levels of detail for game engines.
Plant level_of_detail(const Plant& plant, double ratio);

}  // namespace anthesis::flower
