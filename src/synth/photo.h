#pragma once
/// A simulated photo of a flower with its ground truth (paper 001's input): the RGB image, a
/// mask a petal, which petals hide which and how much of each shows, the camera, the pixel of
/// the flower's centre, and the session a careful user of the photo method would give.
#include <string>
#include <vector>

#include "core/image.h"
#include "core/options.h"
#include "flower/plant.h"
#include "flower/session.h"
#include "render/render.h"

namespace anthesis::synth {

/// Ranges are in photo_option_table().
struct PhotoOptions {
  int width = 800;             ///< pixels
  int height = 800;
  double azimuth = 0;          ///< degrees about +Y
  double elevation = 80;       ///< degrees; 90 looks straight down on an upward flower, lower is oblique
  bool orthographic = true;    ///< parallel projection, paper 001's assumption; false: perspective
  double fov = 30;             ///< perspective field of view, degrees
  bool clutter = false;        ///< a cluttered background (foliage-like blobs) instead of a plain one
  core::Vec4 background = core::Vec4(0.93, 0.93, 0.90, 1.0);  ///< plain background, sRGB
  int antialias = 2;           ///< rays a pixel along each axis
  uint64_t seed = 1;           ///< sampling and clutter
  core::ProgressFn progress = {};  ///< told the fraction done; returning false cancels (core::Cancelled)
};

/// Every number and flag of PhotoOptions with its range, unit and help.
const core::OptionTable<PhotoOptions>& photo_option_table();

/// One petal (or sepal) in the photo.
struct PetalTruth {
  int organ = -1;              ///< index into Plant::organs
  std::string name;
  int visible_pixels = 0;      ///< pixels whose centre ray meets this petal first
  int silhouette_pixels = 0;   ///< pixels whose centre ray meets it at all (among the first 16 organs on the ray)
  double visibility = 0;       ///< visible / silhouette
  std::vector<int> occluded_by;  ///< organs (petals or others) in front of it somewhere, by pixels hidden
  int layer = 0;               ///< 0: no petal in front of it; else 1 + the highest layer of a petal hiding it
};

struct Photo {
  core::Image image;                 ///< the photo, RGB (opaque)
  std::vector<int> organ;            ///< organ seen at each pixel centre, -1 background
  std::vector<PetalTruth> petals;    ///< petals and sepals, in plant order
  render::Camera camera;
  core::Vec2 centre_pixel;           ///< where the receptacle's top projects
  core::Vec3 centre_point;           ///< the receptacle's top, plant units
  core::Vec3 axis = core::Vec3::UnitY();  ///< the receptacle's axis (unit, plant frame): the flower's axis R
  std::vector<std::string> organ_names;  ///< every organ's name, by index
  /// What a careful user gives paper 001's method: the centre click (the truth's), a GrabCut
  /// box about the head, background dots on the leaves and stem that show inside it, a scribble
  /// a petal in its layer when petals hide petals, the tilt. Its image is "photo.png".
  flower::PhotoSession session;
  /// A binary mask (white where the petal is seen), for `PetalTruth` number `n`.
  core::Image mask(size_t n) const;
  /// The truth as JSON (camera, centre, petals).
  std::string truth_json() const;
};

/// Throws InputError for bad options or a plant without triangles.
Photo simulate_photo(const flower::Plant& plant, const PhotoOptions& opt = {});

/// The top of the receptacle along its axis (plant units) and that axis; the plant's highest
/// flower-head point and +Y when it has no receptacle.
void receptacle_top(const flower::Plant& plant, core::Vec3& top, core::Vec3& axis);

}  // namespace anthesis::synth
