#pragma once
/// Assembles components into a flower (paper 004, Section 3.2): a stem with leaves, a
/// receptacle at its top, a calyx of sepals, one or two whorls of petals, a ring of stamens
/// and a pistil. Each organ is a child of the organ it grows from.
#include <cstdint>

#include "flower/plant.h"
#include "procedural/petal_texture.h"
#include "procedural/shaft.h"
#include "procedural/sheet.h"

namespace anthesis::procedural {

struct FlowerParams {
  // Petals: two alternating whorls when the count is even, else one.
  int petal_count = 6;             ///< [5, 12]
  SheetParams petal = {.length = 0.042, .width = 0.026, .widest_at = 0.62, .base_width = 0.1,
                       .tip_sharpness = 0.45, .curl = -0.35, .cup = 0.35, .wave = 0.02};
  double petal_open = 58.0;        ///< degrees between the petal's base and the flower axis (paper's beta)
  double inner_open = 42.0;        ///< degrees, the inner whorl's opening when there are two
  double petal_size_random = 0.08; ///< relative size jitter a petal
  double petal_angle_random = 4.0; ///< degrees of jitter in opening and rotation
  PetalTextureParams texture;      ///< petal colours

  int sepal_count = 5;             ///< [0, 12]
  SheetParams sepal = {.length = 0.016, .width = 0.006, .widest_at = 0.35, .base_width = 0.35,
                       .tip_sharpness = 0.9, .curl = 0.2, .cup = 0.3, .rows = 8, .columns = 3};
  double sepal_open = 105.0;       ///< degrees from the flower axis
  core::Vec3 sepal_color = core::Vec3(0.22, 0.42, 0.12);  ///< linear RGB

  int stamen_count = 14;           ///< [0, 60]
  double stamen_length = 0.014;    ///< m
  double stamen_tilt = 22.0;       ///< degrees from the axis
  core::Vec3 filament_color = core::Vec3(0.85, 0.78, 0.55);  ///< linear RGB
  core::Vec3 anther_color = core::Vec3(0.78, 0.42, 0.03);    ///< linear RGB

  double pistil_length = 0.017;    ///< m
  core::Vec3 pistil_color = core::Vec3(0.55, 0.7, 0.25);  ///< linear RGB

  core::Vec3 receptacle_diameters = core::Vec3(0.009, 0.007, 0.009);  ///< m, x y z (paper's three diameters)
  core::Vec3 receptacle_color = core::Vec3(0.3, 0.5, 0.12);          ///< linear RGB

  double stem_height = 0.16;       ///< m
  double stem_radius = 0.0024;     ///< m at the base
  double stem_sway = 0.02;         ///< m, sideways offset of the top
  core::Vec3 stem_color = core::Vec3(0.16, 0.36, 0.08);  ///< linear RGB

  int leaf_count = 2;              ///< [0, 8]
  SheetParams leaf = {.length = 0.07, .width = 0.028, .control_points = 6, .widest_at = 0.38, .base_width = 0.06,
                      .tip_sharpness = 0.85, .curl = -0.55, .cup = 0.18, .rows = 20, .columns = 5};
  double leaf_rise = 38.0;         ///< degrees above the horizontal at the leaf base
  core::Vec3 leaf_color = core::Vec3(0.07, 0.22, 0.04);  ///< linear RGB
};

/// Throws InputError naming the first parameter outside its range.
void check_flower_params(const FlowerParams& p);

/// A flower from parameters and a seed; the same inputs give the same plant.
flower::Plant generate_flower(const FlowerParams& p = {}, uint64_t seed = 1);

}  // namespace anthesis::procedural
