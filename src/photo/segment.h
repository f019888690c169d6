#pragma once
/// The flower in a photo, apart from its background (paper 001, Sec. 4): GrabCut [RKB04] from
/// the session's box and strokes, or from a box found automatically, run on the photo
/// downscaled (GrabCut's graph cut is most of preprocessing's time), then cleaned: the largest
/// piece, its holes filled, thin stems cut off.
#include <cstdint>
#include <string>
#include <vector>

#include "core/image.h"
#include "flower/session.h"

namespace anthesis::photo {

struct SegmentOptions {
  /// GrabCut runs on the photo scaled so its longer side is at most this many pixels (the mask is
  /// scaled back up); 0: at full size. 320 keeps a megapixel photo's segmentation near 0.1 s.
  int max_side = 320;
  /// Downscaled, the edge is then cut again at full size within this many pixels of it, from
  /// the colour models found (0: not). On a simulated cosmos at 800 x 800 a band of 4 raised the
  /// agreement with the truth from 0.916 to 0.921 for a sixth of a second more on a megapixel.
  int refine_band = 0;
  int iterations = 5;          ///< GrabCut's iterations (OpenCV's own default is 1; RKB04 iterate to convergence)
  /// Thin parts cut off (stems, a leaf's petiole): an opening of this radius, as a fraction of
  /// the flower's equivalent diameter (the diameter of a disc of its area); 0: none.
  double stem_cut = 0.04;
  /// Without a box in the session: the background's colour is taken from a border of this
  /// fraction of the photo's size, and pixels far from it make the first guess of the flower.
  double border = 0.03;
};

/// A binary mask the photo's size.
struct Segmentation {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> mask;  ///< row-major, 1 on the flower, 0 on the background
  int pixels = 0;             ///< flower pixels
  /// How GrabCut was started: "rectangle", "rectangle and strokes", "strokes" (on the automatic
  /// start), "automatic", "automatic (the box covers the photo)", "automatic (a centred box)"
  /// (the automatic start found nothing: a box over the photo's middle 80%).
  std::string source;
  core::Vec2 box_min = core::Vec2::Zero();  ///< the box GrabCut started from, pixels
  core::Vec2 box_max = core::Vec2::Zero();
  double scale = 1.0;         ///< the size GrabCut ran at, over the photo's
  bool at(int x, int y) const { return mask[static_cast<size_t>(y) * width + x] != 0; }
};

/// The flower's mask. `session` may be null (all automatic); its rectangle and strokes, where
/// given, start GrabCut. Throws InputError for an empty photo, a session whose size is not the
/// photo's, or a box or stroke outside the photo; a photo in which nothing stands out from the
/// background gives InputError too ("no flower found").
Segmentation segment_flower(const core::Image& photo, const flower::PhotoSession* session, const SegmentOptions& opt = {});

/// The background's colour off the flower (sRGB bytes): its per-channel median, and its spread,
/// the median distance to that (robust to the stem and leaves, which are off the flower too).
/// spread is 0 when the mask covers the photo.
struct BackgroundColour {
  core::Vec3 colour = core::Vec3::Zero();
  double spread = 0;
  /// Whether a colour is the background's: within `spreads` of its median.
  bool near(const core::Vec3& c, double spreads) const { return spread > 0 && (c - colour).norm() < spreads * spread; }
};
BackgroundColour background_colour(const core::Image& photo, const Segmentation& s);

/// The photo with each background pixel given the colour of the nearest flower pixel: a texture
/// whose filtering at a petal's edge does not pick up the background.
core::Image fill_background(const core::Image& photo, const Segmentation& s);

/// The mask as an image: white on the flower, black elsewhere.
core::Image mask_image(const Segmentation& s);

}  // namespace anthesis::photo
