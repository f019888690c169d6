#pragma once
/// Headless ray-traced previews of a Plant (Embree): smooth normals, per-organ materials and
/// textures, a soft key light with soft shadows, sky light with ambient occlusion.
#include <cstdint>
#include <string>

#include "core/image.h"
#include "flower/plant.h"

namespace anthesis::render {

enum class Projection { Perspective, Orthographic };

struct RenderOptions {
  int width = 800;                   ///< pixels, [16, 8192]
  int height = 800;                  ///< pixels, [16, 8192]
  double azimuth = 30.0;             ///< degrees about +Y; 0 looks from +Z toward -Z
  double elevation = 25.0;           ///< degrees above the horizon, [-89, 89]
  Projection projection = Projection::Perspective;
  double fov = 30.0;                 ///< vertical field of view, degrees (perspective)
  double margin = 1.06;              ///< frame size over the tight fit of the plant
  bool frame_flowers = false;        ///< fit the frame to the flowers only (not stems and leaves)
  core::Vec4 background = core::Vec4(0.96, 0.96, 0.94, 1.0);  ///< sRGB + alpha; alpha 0 is transparent
  int antialias = 2;                 ///< primary rays per pixel along each axis, [1, 8]
  int ao_samples = 16;               ///< sky-light rays per primary hit, [0, 256]
  int shadow_samples = 4;            ///< key-light rays per primary hit, [1, 64]
  uint64_t seed = 1;                 ///< sampling seed; the same seed gives the same image
};

/// Throws InputError for out-of-range options or a plant without triangles.
core::Image render_plant(const flower::Plant& plant, const RenderOptions& opt = {});

/// Parses "#rrggbb", "#rrggbbaa", "none" or "transparent" into sRGB + alpha; InputError otherwise.
core::Vec4 parse_color(const std::string& text);

}  // namespace anthesis::render
