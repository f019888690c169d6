#pragma once
/// A simple petal texture for the first flower: colour from the base to the tip, a central
/// vein, and faint streaks along the petal. (The full mask-based synthesis of paper 004,
/// Section 4, grows from here.)
#include "core/image.h"
#include "core/random.h"

namespace anthesis::procedural {

struct PetalTextureParams {
  core::Vec3 base_color = core::Vec3(1.0, 0.93, 0.55);  ///< sRGB at the base of the petal
  core::Vec3 main_color = core::Vec3(0.93, 0.36, 0.62); ///< sRGB over most of the petal
  core::Vec3 tip_color = core::Vec3(0.98, 0.62, 0.78);  ///< sRGB at the tip
  double base_extent = 0.22;   ///< fraction of the length the base colour covers
  double vein_strength = 0.25; ///< darkening along the central vein, [0, 1]
  int streaks = 9;             ///< faint streaks from the base toward the tip
  double streak_strength = 0.12;
  int size = 256;              ///< pixels a side
};

/// UV layout of build_sheet: u across, v = 0 at the tip and 1 at the base.
core::Image petal_texture(const PetalTextureParams& p, core::Random& rng);

}  // namespace anthesis::procedural
