#pragma once
/// Wind for real-time engines (issue 26): a looping sway of the whole flower about its base and
/// a flutter of its petals, sepals and leaves, as a glTF animation.
#include <cstdint>

#include "core/options.h"
#include "flower/plant.h"

namespace anthesis::procedural {

/// Ranges are in wind_option_table().
struct WindOptions {
  double sway = 4.0;          ///< degrees the flower leans about its base at most
  double frequency = 0.5;     ///< sway cycles a second
  double flutter = 5.0;       ///< degrees petals, sepals and leaves turn about their own width at most
  int flutter_ratio = 3;      ///< flutter cycles a sway cycle (whole, so the loop is seamless)
  int cycles = 1;             ///< sway cycles in the loop
  int fps = 30;               ///< keyframes a second
  uint64_t seed = 1;          ///< the flutter's phases, organ by organ
};

const core::OptionTable<WindOptions>& wind_option_table();

/// Appends the animation "wind" (the plant's other animations are kept): each root organ turns
/// about its origin (a stem's base) on an ellipse of leaning directions, and each petal, sepal
/// and leaf about its own x axis (across the sheet), every motion a whole number of cycles in
/// the loop, so its first and last keys are equal and it plays seamlessly on repeat. Rotations
/// compose with each organ's rest rotation. Throws InputError on options out of range.
void add_wind(flower::Plant& plant, const WindOptions& opt = {});

}  // namespace anthesis::procedural
