#pragma once
/// Preprocessing of a CT volume for paper 000 (Sections 3.2, 4 and 6): intensities on the
/// 8-bit scale the paper's values assume, the foreground V_f (a threshold AND Sauvola's
/// binarisation), the distance d^b to V_f's boundary, the structure tensor T = G_sigma * (J^T J)
/// (Eq. 3-4) with its eigen-decomposition, and the centeredness D (Eq. 7). Everything here is
/// in voxel units (index space, one voxel pitch = 1), as the paper gives its parameters.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/progress.h"
#include "core/types.h"
#include "volume/volume.h"

namespace anthesis::ct {

using core::Mat3;
using core::Vec3;

struct PreprocessOptions {
  double threshold = -1.0;       ///< 8-bit intensity of the global threshold; < 0: found from the histogram
  /// How a threshold is found from the histogram: 0, Otsu's; k > 0, this many standard
  /// deviations of the air's noise above its peak (never above Otsu's), which keeps faint thin
  /// organs (filaments) that Otsu's splits between the classes drops.
  double background_sigmas = 0.0;
  /// The global threshold in the volume's own units (a session's), mapped onto the 8-bit scale
  /// with the range the scale is made from; set, it takes the place of `threshold`.
  std::optional<double> input_threshold;
  double sauvola_k = 0.2;        ///< Sauvola's k (paper: 0.2)
  int sauvola_radius = 5;        ///< voxels: the window is (2r+1)^3 (paper: 5)
  double sauvola_range = 128.0;  ///< R, the dynamic range of the standard deviation (8-bit: 128)
  double sigma = 1.5;            ///< voxels, the Gaussian of Eq. 4 (paper: 1.5 voxel pitches)
  int centeredness_radius = 5;   ///< voxels, the window of I_max and I_min in Eq. 7 (paper: 5)
  double min_centeredness = 0.01;  ///< D is clamped to [this, 1] so the metrics stay positive definite
  int tensor_margin = 2;         ///< voxels around V_f where the tensor's eigen-decomposition is kept
  core::ProgressFn progress = {};
};

/// The eigen-decomposition of T at one voxel: lambda[0] >= lambda[1] >= lambda[2] (all >= 1,
/// since T = I + a structure tensor), e[0..2] the unit eigenvectors (index space).
struct TensorFrame {
  float lambda[3] = {1, 1, 1};
  float e[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  Vec3 axis(int i) const { return Vec3(e[i][0], e[i][1], e[i][2]); }
  /// U = (e1, e2, e3) as columns.
  Mat3 frame() const;
};

struct Preprocessed {
  volume::Grid grid;                 ///< the input's grid (for physical positions)
  volume::Volume<uint8_t> intensity;   ///< I on the 8-bit scale
  volume::Volume<uint8_t> foreground;  ///< V_f: 1 inside
  volume::Volume<float> boundary;      ///< d^b: voxels from V_f's boundary (0 on boundary voxels, 0 outside V_f)
  volume::Volume<float> centeredness;  ///< D of Eq. 7 in [min_centeredness, 1]
  std::vector<int32_t> tensor_slot;    ///< a voxel's index into `tensors`, -1 where not kept
  std::vector<TensorFrame> tensors;    ///< T's eigen-decomposition within tensor_margin of V_f
  double threshold = 0.0;              ///< the global threshold used (8-bit)
  double input_min = 0.0, input_max = 255.0;  ///< the input's range that the 8-bit scale spans
  /// A value in the input's own units (a session's threshold) on the 8-bit scale.
  double to_8bit(double input_value) const {
    return input_max > input_min ? (input_value - input_min) * 255.0 / (input_max - input_min) : input_value;
  }
  int64_t foreground_voxels = 0;
  size_t bytes() const;                ///< memory held

  bool inside(const Vec3& index) const;  ///< a continuous index within the volume
  bool in_foreground(int64_t voxel) const { return foreground.data[static_cast<size_t>(voxel)] != 0; }
  /// The index-space centre of a voxel.
  Vec3 centre(int64_t voxel) const {
    const auto& d = grid.dims;
    return Vec3(static_cast<double>(voxel % d[0]), static_cast<double>((voxel / d[0]) % d[1]), static_cast<double>(voxel / (d[0] * d[1])));
  }
  /// The tensor frame at the voxel nearest `index`; the identity frame where none is kept.
  const TensorFrame& tensor_at(int64_t voxel) const;
};

/// The offsets (di, dj, dk) of a voxel's 26 neighbours.
const std::array<std::array<int, 3>, 26>& neighbour_offsets();

/// The 26-connected component of `seed` among the voxels `take(voxel)` accepts, in breadth-first
/// order from the seed (which the caller has checked). Marks each voxel reached in `seen`, one
/// byte a voxel of `grid`, which the caller keeps across calls so no voxel is flooded twice.
template <class Take>
std::vector<int64_t> flood_component(const volume::Grid& grid, int64_t seed, std::vector<uint8_t>& seen, const Take& take) {
  const auto& d = grid.dims;
  std::vector<int64_t> comp{seed};
  seen[static_cast<size_t>(seed)] = 1;
  for (size_t q = 0; q < comp.size(); ++q) {
    const int64_t u = comp[q];
    const int64_t ui = u % d[0], uj = (u / d[0]) % d[1], uk = u / (d[0] * d[1]);
    for (const auto& o : neighbour_offsets()) {
      const int64_t ni = ui + o[0], nj = uj + o[1], nk = uk + o[2];
      if (!grid.contains(ni, nj, nk)) continue;
      const int64_t w = ni + d[0] * (nj + d[1] * nk);
      if (seen[static_cast<size_t>(w)] || !take(w)) continue;
      seen[static_cast<size_t>(w)] = 1;
      comp.push_back(w);
    }
  }
  return comp;
}

/// I on the 8-bit scale: uint8 as it is, uint16 and float mapped linearly from [min, max]
/// onto 0-255 (`range`, when given, receives that [min, max]). Throws InputError for an empty,
/// constant or non-finite volume.
volume::Volume<uint8_t> intensity_8bit(const volume::AnyVolume& v, volume::Stats* range = nullptr);

/// Sauvola and Pietikainen's binarisation in 3D: 1 where I > m (1 + k (s / R - 1)), m and s the
/// mean and standard deviation of the (2r+1)^3 window (clipped at the border), from summed
/// volumes in O(voxels).
volume::Volume<uint8_t> sauvola(const volume::Volume<uint8_t>& v, double k, int radius, double range);

/// Otsu's threshold of the 8-bit histogram (the one that maximises the between-class variance).
int otsu_threshold(const volume::Volume<uint8_t>& v);

/// The air's peak in the histogram plus k times its noise's standard deviation (from the
/// peak's half width), at most Otsu's threshold, and at least 2 levels above the peak.
int background_threshold(const volume::Volume<uint8_t>& v, double k);
/// The largest or smallest value within a (2r+1)^3 window of each voxel (separable running
/// extrema, O(voxels) whatever r).
volume::Volume<uint8_t> box_max(const volume::Volume<uint8_t>& v, int radius);
volume::Volume<uint8_t> box_min(const volume::Volume<uint8_t>& v, int radius);

/// Everything above for one volume. Throws InputError for a volume without foreground, or one
/// of less than 3 voxels along an axis.
Preprocessed preprocess(const volume::AnyVolume& v, const PreprocessOptions& opt = {});

}  // namespace anthesis::ct
