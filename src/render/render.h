#pragma once
/// Headless ray-traced previews of a Plant (Embree): smooth normals, per-organ materials and
/// textures (alpha-masked ones cut away), a soft key light with soft shadows, sky light with
/// ambient occlusion.
#include <cstdint>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "core/options.h"
#include "core/progress.h"
#include "flower/plant.h"

namespace anthesis::render {

using core::Camera;
using core::Projection;

/// Ranges are in render_option_table().
struct RenderOptions {
  int width = 800;                   ///< pixels
  int height = 800;                  ///< pixels
  double azimuth = 30.0;             ///< degrees about +Y; 0 looks from +Z toward -Z
  double elevation = 25.0;           ///< degrees above the horizon
  Projection projection = Projection::Perspective;
  double fov = 30.0;                 ///< vertical field of view, degrees (perspective)
  double margin = 1.06;              ///< frame size over the tight fit of the plant
  bool frame_flowers = false;        ///< fit the frame to the flowers only (not stems and leaves); nearer leaves are clipped
  double zoom = 1.0;                 ///< > 1 moves in (the frame that fits, divided by it)
  bool has_target = false;           ///< look at `target` instead of the framed plant's centre
  core::Vec3 target = core::Vec3::Zero();  ///< metres
  core::Vec4 background = core::Vec4(0.96, 0.96, 0.94, 1.0);  ///< sRGB + alpha; alpha 0 is transparent
  int antialias = 2;                 ///< primary rays per pixel along each axis
  int ao_samples = 16;               ///< sky-light rays per primary hit
  int shadow_samples = 4;            ///< key-light rays per primary hit
  uint64_t seed = 1;                 ///< sampling seed; the same seed gives the same image
  bool flat = false;                 ///< unlit: every surface its organ's base colour (ID renders, masks)
  bool jitter = true;                ///< jittered subpixel samples; false: at the subpixel centres
  int id_layers = 0;                 ///< organs recorded along each pixel's centre ray, front to back
  bool record_normals = false;       ///< record each pixel's centre-ray surface normal (RenderOutput::normal)
  /// Render through this camera (its width and height replaced by the options') instead of
  /// framing the plant from azimuth and elevation; impostor cards are baked so.
  const Camera* camera = nullptr;
  core::ProgressFn progress = {};    ///< told the fraction of rows done; returning false cancels (core::Cancelled)
};

/// Every number of RenderOptions with its range, unit and help (render_plant checks them).
const core::OptionTable<RenderOptions>& render_option_table();

/// A render with what it saw: the camera, the organ hit by each pixel's centre ray (-1 for
/// none) and, when asked, every organ along that ray.
struct RenderOutput {
  core::Image image;
  Camera camera;
  std::vector<int> organ;   ///< width x height, row by row: index into Plant::organs, or -1
  std::vector<int> layers;  ///< width x height x id_layers: organs front to back, -1 after the last
  /// width x height, when record_normals: the unit shading normal (world frame, turned toward
  /// the eye) where the centre ray meets the plant, zero where it meets nothing.
  std::vector<core::Vec3> normal;
};
RenderOutput render_plant_output(const flower::Plant& plant, const RenderOptions& opt = {});

/// Throws InputError for out-of-range options or a plant without triangles.
core::Image render_plant(const flower::Plant& plant, const RenderOptions& opt = {});

/// A background the plant stands out on: the default light one, unless the plant's mean colour
/// is light too (white petals, a grey solid), then a slate grey.
core::Vec4 contrasting_background(const flower::Plant& plant);

/// Parses "#rrggbb", "#rrggbbaa", "none" or "transparent" into sRGB + alpha; InputError otherwise.
core::Vec4 parse_color(const std::string& text);

}  // namespace anthesis::render
