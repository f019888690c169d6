#pragma once
/// Texture synthesis after paper 004, Section 4: per-vertex colour-density masks on the flat
/// petal (streaks along shortest paths from the root, Eq. 6-7; contour, root and colour-change
/// curves; randomness), leaf veins (Fig. 14), and disturbed plain colours for the receptacle
/// and stamens; each baked into a PNG-ready image mapped by the organ's UVs.
#include <algorithm>
#include <vector>

#include "core/image.h"
#include "core/random.h"
#include "procedural/sheet.h"

namespace anthesis::procedural {

struct PetalTextureParams {  ///< paper 004 Table 10, plus root_color, root_mix, streak_num, size
  core::Vec3 color = core::Vec3(0.85, 0.16, 0.42);  ///< linear RGB
  double contour_width = 0.18, contour_weight = 0.85;
  double streak_width = 0.035, max_weight = 1.1, min_weight = 0.9;
  double root_width = 0.22, root_weight = 0.85;
  int curve_num = 0;
  double curve_weight = 1.0;
  double weight_random = 0.03;
  core::Vec3 root_color = core::Vec3(1.0, 0.85, 0.3);
  double root_mix = 0.6;
  int streak_num = 9;
  int size = 128;
  int spot_num = 0;  ///< dark spots scattered over the inner half (lilies, foxgloves)
  core::Vec3 spot_color = core::Vec3(0.2, 0.01, 0.04);
  double spot_size = 0.03;  ///< radius over the petal width
};

struct LeafTextureParams {  ///< paper 004 Table 8
  core::Vec3 color = core::Vec3(0.07, 0.22, 0.04);
  double contour_width = 0.08, contour_weight = 0.9;
  double vein_width = 0.035;
  int vein_num = 6;
  double vein_weight = 0.8;
  int curve_num = 1;
  double curve_weight = 0.95;
  double weight_random = 0.04;
  int size = 128;
};

/// Colour from a pigment density: tau = 1 gives the base colour, < 1 paler (toward white),
/// > 1 deeper (c^tau); for one colour at many densities (deep shades from a table).
class Pigment {
 public:
  explicit Pigment(const core::Vec3& color);
  core::Vec3 operator()(double tau) const {
    if (tau <= 1.0) return (core::Vec3::Ones() - (core::Vec3::Ones() - c_) * std::max(tau, 0.0)).cwiseMax(0.0);
    if (!(tau < kTableEnd)) return exact_deep(tau);  // deeper: c^tau
    const double f = (tau - 1.0) * (kTableSteps / (kTableEnd - 1.0));
    const int i = std::min(static_cast<int>(f), kTableSteps - 1);
    return deep_[i] + (f - i) * (deep_[i + 1] - deep_[i]);
  }

 private:
  static constexpr int kTableSteps = 1024;
  static constexpr double kTableEnd = 3.0;
  core::Vec3 exact_deep(double tau) const;
  core::Vec3 c_, log_c_;
  std::vector<core::Vec3> deep_;
};

/// The density of every vertex of the flat petal (the mask of Section 4.1).
std::vector<double> petal_density(const FlatSheet& sheet, const PetalTextureParams& p, core::Random& rng);
/// The streaks' paths in the flat sheet: shortest paths on the mesh from the root to points
/// spread along the outer outline, smoothed (Section 4.1). Draws from rng as petal_texture does
/// after petal_density.
std::vector<std::vector<core::Vec2>> streak_paths(const FlatSheet& sheet, const PetalTextureParams& p, core::Random& rng);
/// The petal texture: densities rasterised in the sheet's UV layout (u across, v from tip).
core::Image petal_texture(const FlatSheet& sheet, const PetalTextureParams& p, core::Random& rng);
core::Image leaf_texture(const SheetOutline& outline, const LeafTextureParams& p, core::Random& rng);
/// A plain colour with a smooth random disturbance (Tables 11-12); `split` puts a second
/// colour on the right half (filament | anther).
core::Image disturbed_texture(const core::Vec3& color, double weight_random, core::Random& rng, int size = 64,
                              const core::Vec3* right_half = nullptr);

}  // namespace anthesis::procedural
