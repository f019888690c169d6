#pragma once
/// Headless ray-traced previews of a Plant (Embree): smooth normals, per-organ materials and
/// textures, a soft key light with soft shadows, sky light with ambient occlusion.
#include <cstdint>
#include <string>
#include <vector>

#include "core/image.h"
#include "flower/plant.h"

namespace anthesis::render {

enum class Projection { Perspective, Orthographic };

struct RenderOptions {
  int width = 800;                   ///< pixels, [16, 8192]
  int height = 800;                  ///< pixels, [16, 8192]
  double azimuth = 30.0;             ///< degrees about +Y; 0 looks from +Z toward -Z
  double elevation = 25.0;           ///< degrees above the horizon, [-90, 90]
  Projection projection = Projection::Perspective;
  double fov = 30.0;                 ///< vertical field of view, degrees (perspective)
  double margin = 1.06;              ///< frame size over the tight fit of the plant
  bool frame_flowers = false;        ///< fit the frame to the flowers only (not stems and leaves)
  core::Vec4 background = core::Vec4(0.96, 0.96, 0.94, 1.0);  ///< sRGB + alpha; alpha 0 is transparent
  int antialias = 2;                 ///< primary rays per pixel along each axis, [1, 8]
  int ao_samples = 16;               ///< sky-light rays per primary hit, [0, 256]
  int shadow_samples = 4;            ///< key-light rays per primary hit, [1, 64]
  uint64_t seed = 1;                 ///< sampling seed; the same seed gives the same image
  bool flat = false;                 ///< unlit: every surface its organ's base colour (ID renders, masks)
  bool jitter = true;                ///< jittered subpixel samples; false: at the subpixel centres
  int id_layers = 0;                 ///< organs recorded along each pixel's centre ray, front to back, [0, 16]
};

/// Where the camera of a render is, and how it maps points to pixels.
struct Camera {
  Projection projection = Projection::Perspective;
  core::Vec3 eye = core::Vec3::Zero();
  core::Vec3 forward = -core::Vec3::UnitZ();  ///< unit, into the scene
  core::Vec3 right = core::Vec3::UnitX();     ///< unit, the image's +x
  core::Vec3 up = core::Vec3::UnitY();        ///< unit, the image's -y (rows run down)
  double half_height = 1.0;  ///< orthographic: half the frame's height (plant units); perspective: tan(fov / 2)
  int width = 0;
  int height = 0;
  /// Pixel coordinates (x right, y down; pixel (i, j) covers [i, i+1) x [j, j+1)) of a point.
  core::Vec2 project(const core::Vec3& p) const;
  /// The ray through pixel coordinates (x, y): origin and unit direction.
  void ray(double x, double y, core::Vec3& origin, core::Vec3& direction) const;
};

/// A render with what it saw: the camera, the organ hit by each pixel's centre ray (-1 for
/// none) and, when asked, every organ along that ray.
struct RenderOutput {
  core::Image image;
  Camera camera;
  std::vector<int> organ;   ///< width x height, row by row: index into Plant::organs, or -1
  std::vector<int> layers;  ///< width x height x id_layers: organs front to back, -1 after the last
};
RenderOutput render_plant_output(const flower::Plant& plant, const RenderOptions& opt = {});

/// Throws InputError for out-of-range options or a plant without triangles.
core::Image render_plant(const flower::Plant& plant, const RenderOptions& opt = {});

/// Parses "#rrggbb", "#rrggbbaa", "none" or "transparent" into sRGB + alpha; InputError otherwise.
core::Vec4 parse_color(const std::string& text);

}  // namespace anthesis::render
