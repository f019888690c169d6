#pragma once
/// Each fitted petal's own texture (paper 001, Sec. 4, "each petal textured from its photo
/// region in the primitive's UVs"): one image a petal over the template's chart, whose UVs all
/// the petals share (they are copies of one template). A texel takes the photo's colour where
/// its point of the fitted petal projects inside that petal's seen region; a hidden texel takes
/// its mirror image's across the main axis where that one shows (petals are near symmetric);
/// what is left, and a margin round the chart against bleeding at its edge, is inpainted in UV
/// space (OpenCV's Telea inpainting). Seen texels the colour of the background are taken as
/// hidden (PetalTextureOptions::background_reject). So a petal's hidden part is coloured from the petal
/// itself, never from the petal in front of it or the background, and no triangle's UVs span
/// more than its own petal.
#include <cstdint>
#include <memory>
#include <vector>

#include "core/image.h"
#include "photo/petal_mesh.h"
#include "photo/petals.h"

namespace anthesis::photo {

struct PetalTextureOptions {
  double texels_per_pixel = 1.0;  ///< the textures' resolution against the photo's, along the chart
  int max_side = 512;             ///< a texture's longer side at most, texels
  bool mirror = true;             ///< hidden texels from their mirror image first, then inpainting
  double inpaint_radius = 3.0;    ///< texels (cv::inpaint's neighbourhood)
  /// A seen texel whose colour is the background's rather than its petal's counts as hidden:
  /// nearer the background's mean colour (the photo off the flower) than the petal's, and within
  /// this many times the background's spread of it. Where the segmentation took in background
  /// between two petals (a narrow gap joined by GrabCut's smoothness), that background stays off
  /// the petal. Only for petals whose mean is farther than three spreads from the background's
  /// (a white flower on white keeps every texel). 0: off.
  double background_reject = 2.0;
};

struct PetalTextures {
  int width = 0, height = 0;  ///< every petal's texture's size, texels
  std::vector<Vec2> uvs;      ///< one a template vertex, in [0, 1]^2 (v down), shared by all petals
  /// One a petal (null where its mesh is empty).
  std::vector<std::shared_ptr<const core::Image>> textures;
  /// One a petal: of the texels its mesh covers, the fraction that show in the photo, and the
  /// fraction filled from their mirror image (the rest was inpainted).
  std::vector<double> seen, mirrored;
  /// Where each texel's colour came from, row-major, one map a petal (empty where it has none).
  enum Source : uint8_t { from_photo = 0, from_mirror = 1, inpainted = 2, margin = 3 };
  std::vector<std::vector<uint8_t>> sources;
};

/// The textures of the fitted petals in `fit` (camera frame, pixels, o at the origin) from the
/// photo, its segmentation (a petal's seen region is inside its contour and on the flower), the
/// background's colour off it (background_colour, for background_reject) and the partition whose
/// petal k is fit.petals[k]. Throws InputError for options out of range.
PetalTextures texture_petals(const core::Image& photo, const Segmentation& segmentation, const BackgroundColour& background,
                             const Partition& partition, const PetalMeshFit& fit, const PetalTextureOptions& opt = {});

}  // namespace anthesis::photo
