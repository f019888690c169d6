#pragma once
/// Voxel segmentations scored against a ground-truth label volume, organ by organ: the segment
/// that holds most of each truth organ, its Dice overlap, which other organs that segment also
/// holds (merged), and its topology as a solid (components, tunnels, cavities). Paper 000's
/// Fig. 15 shows thresholding, graph cut and region growing merging touching petals and getting
/// their topology wrong; this counts both, for any segmentation, the CT fit's own label volume
/// included.
#include <cstdint>
#include <string>
#include <vector>

#include "volume/volume.h"

namespace anthesis::eval {

/// The topology of a set of voxels taken as closed unit cubes (26-connected; the background
/// 6-connected): Betti numbers from the cubical complex's Euler characteristic.
struct VoxelTopology {
  int64_t voxels = 0;
  int components = 0;   ///< b0
  int tunnels = 0;      ///< b1 (handles and through-holes: a merged sheet that closes a ring)
  int cavities = 0;     ///< b2 (enclosed background)
  int64_t euler = 0;    ///< b0 - b1 + b2
  bool ball_like() const { return components == 1 && tunnels == 0 && cavities == 0; }
};

/// The topology of `mask`'s voxels whose value is `value`, within the box lo..hi (inclusive,
/// voxel indices; the whole volume when hi < lo).
VoxelTopology voxel_topology(const volume::Volume<uint16_t>& mask, uint16_t value, std::array<int64_t, 3> lo = {0, 0, 0},
                             std::array<int64_t, 3> hi = {-1, -1, -1});

struct SegmentScoreOptions {
  /// A segment holds another organ when it covers at least this fraction of that organ's voxels.
  double hold_fraction = 0.3;
  /// A truth organ is found when its best segment covers at least this fraction of it.
  double found_fraction = 0.3;
};

/// One truth organ's best segment.
struct OrganSegmentScore {
  int truth_label = 0;
  std::string name;
  int segment = 0;                 ///< the segment covering most of it (0: none)
  int64_t truth_voxels = 0;
  int64_t segment_voxels = 0;
  int64_t overlap = 0;
  double dice = 0.0;               ///< 2 |T n S| / (|T| + |S|)
  bool found = false;              ///< overlap >= found_fraction of the organ
  std::vector<std::string> merged_with;  ///< other scored organs the segment holds
  VoxelTopology topology;          ///< the segment's
  bool merged() const { return !merged_with.empty(); }
  bool topology_ok() const { return found && topology.ball_like(); }
};

struct SegmentationScore {
  std::vector<OrganSegmentScore> organs;
  int found = 0;                   ///< organs whose best segment covers enough of them
  int merged = 0;                  ///< organs whose best segment holds another scored organ too
  int topology_wrong = 0;          ///< organs not found, or whose segment is not one ball-like solid
  int separated = 0;               ///< found, not merged, topology right
  double mean_dice = 0.0;
  std::vector<std::string> absent;  ///< organs listed that the truth holds no voxel of (not scored)
  std::string to_markdown(const std::string& title) const;
};

/// A truth organ to score: its label in the truth volume and its name.
struct ScoredOrgan {
  int label = 0;
  std::string name;
};

/// Scores `segments` (a label volume, 0 unlabelled, on the truth's grid) against `truth` for
/// the organs listed that the truth holds voxels of (an organ outside the scan is `absent`).
/// Throws InputError when the grids differ.
SegmentationScore score_segmentation(const volume::Volume<uint16_t>& truth, const volume::Volume<uint16_t>& segments,
                                     const std::vector<ScoredOrgan>& organs, const SegmentScoreOptions& opt = {});

}  // namespace anthesis::eval
