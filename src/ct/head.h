#pragma once
/// The heads of pistils and stamens (paper 000, Sec. 4.2): a stigma or anther grown from the
/// user's seeds by seeded region growing (Adams and Bischof 1994) within an intensity
/// threshold, and its boundary meshed as a closed surface. Index space.
#include <cstdint>
#include <vector>

#include "core/mesh.h"
#include "ct/organ_mask.h"

namespace anthesis::ct {

struct HeadOptions {
  /// 8-bit intensity: a voxel joins while |I - the region's mean| stays within this (the
  /// paper's user-specified threshold)
  double threshold = 40.0;
  int64_t max_voxels = 200000;  ///< a region that would grow larger stops there (a leak into the flower)
  double smoothing = 0.7;       ///< voxels, the Gaussian the region's indicator is smoothed by before meshing
  int seed_reach = 2;           ///< voxels: a seed moves to the brightest open voxel this near (0: stays)
};

struct Head {
  std::vector<int64_t> voxels;  ///< the region, in increasing order
  core::TriangleMesh mesh;      ///< closed, outward-facing, index space
  double mean_intensity = 0.0;  ///< 8-bit
  bool capped = false;          ///< it reached max_voxels
};

/// Adams and Bischof's seeded region growing: the 6-neighbours of the region wait in a queue
/// ordered by their intensity's distance from the region's running mean; the nearest joins,
/// until the nearest is farther than the threshold. Only V_f voxels that no earlier organ holds
/// (in `mask`, which may be null) join; a seed starts at the brightest such voxel within
/// `seed_reach` voxels.
/// Throws InputError when no seed has one.
Head grow_head(const Preprocessed& pre, const std::vector<Vec3>& seeds, const OrganMask* mask, const HeadOptions& opt = {});

/// Several heads grown at once, competing, as Adams and Bischof grow several seeded regions: one
/// queue holds every region's neighbours, and a voxel leaving it joins the adjacent region whose
/// running mean it is nearest (within that region's threshold), so two touching anthers split
/// between their seeds instead of the first taking both. One set of seeds and options a head.
std::vector<Head> grow_heads(const Preprocessed& pre, const std::vector<std::vector<Vec3>>& seeds, const OrganMask* mask,
                             const std::vector<HeadOptions>& opt);

/// The closed surface about a set of voxels: their indicator, smoothed, at iso 0.5 (OpenVDB's
/// volume-to-mesh), oriented outward. Empty for no voxels.
core::TriangleMesh region_surface(const std::array<int64_t, 3>& dims, const std::vector<int64_t>& voxels, double smoothing);

}  // namespace anthesis::ct
