#pragma once
/// Gardens (paper 004, Fig. 17): many varied flowers of chosen presets laid out on a ground
/// patch in blossom clusters, as a scene of a few prototype flowers and many instances.
#include <cstdint>
#include <string>
#include <vector>

#include "core/options.h"
#include "flower/scene.h"
#include "procedural/params.h"

namespace anthesis::procedural {

/// A kind of flower in a garden: its parameters and its share of the blossom clusters.
struct GardenSpecies {
  std::string name;   ///< names its prototypes and instances ("tulip.3", "flower.12.tulip")
  ParamSet params;
  double weight = 1.0;  ///< relative share of the clusters, > 0
};

/// Ranges are in garden_option_table().
struct GardenOptions {
  int count = 60;                    ///< flowers
  uint64_t seed = 1;
  std::vector<std::string> presets = {"daisy", "tulip", "poppy", "cosmos"};  ///< used when `species` is empty, weight 1 each
  std::vector<GardenSpecies> species = {};  ///< one's own flowers (parameter files, --set), with mix weights
  double size = 0.0;                 ///< side of the square ground patch, m; 0: from the count
  int variants = 6;                  ///< distinct flowers a preset (seeds)
  double spacing = 0.12;             ///< typical distance between neighbouring flowers, m
};

/// Every number of GardenOptions with its range, unit and help.
const core::OptionTable<GardenOptions>& garden_option_table();

/// The garden; the same options give the same scene. Throws InputError on bad options.
flower::Scene make_garden(const GardenOptions& opt);

}  // namespace anthesis::procedural
