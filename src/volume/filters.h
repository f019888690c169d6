#pragma once
/// Volume filters, each parallel over lines or slices (oneTBB): Gaussian smoothing, gradients,
/// the exact Euclidean distance transform and thresholding. Lengths in mm, as the grid's.
#include "volume/volume.h"

namespace anthesis::volume {

struct GaussianOptions {
  double sigma = 1.0;              ///< standard deviation, mm (the CT paper uses 1.5 voxel pitches, Eq. 4)
  double truncate = 3.0;           ///< kernel half-width, in standard deviations
};

/// Separable Gaussian smoothing; the border value is repeated outside the volume. An axis
/// whose kernel would be under one voxel wide is left as it is.
Volume<float> gaussian_smooth(const Volume<float>& v, const GaussianOptions& opt = {});

/// The gradient of a volume in physical coordinates: value units per mm, along the grid's
/// physical axes (direction * (d/di, d/dj, d/dk) / spacing). Central differences inside,
/// one-sided differences at the border.
struct Gradient {
  Volume<float> x, y, z;
  Vec3 at(int64_t i, int64_t j, int64_t k) const {
    return Vec3(x.at(i, j, k), y.at(i, j, k), z.at(i, j, k));
  }
};
Gradient gradient(const Volume<float>& v);
Volume<float> gradient_magnitude(const Gradient& g);

/// Exact Euclidean distance (mm, anisotropic spacing honoured) from every voxel to the nearest
/// voxel where `mask` is non-zero (Felzenszwalb and Huttenlocher's separable lower-envelope
/// algorithm). Voxels of the mask get 0. With an empty mask every distance is infinity.
Volume<float> distance_transform(const Volume<uint8_t>& mask);
/// Signed distance: negative inside the mask (distance to the nearest voxel outside it),
/// positive outside (distance to the nearest voxel in it).
Volume<float> signed_distance(const Volume<uint8_t>& mask);

/// 1 where lo <= value <= hi, else 0.
template <typename T>
Volume<uint8_t> threshold(const Volume<T>& v, double lo, double hi);
Volume<uint8_t> threshold(const AnyVolume& v, double lo, double hi);

}  // namespace anthesis::volume
