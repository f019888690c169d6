#pragma once
/// Fitted organs as voxels (paper 000, Sec. 4.3: "rasterized as a binary volume", so later fits
/// see what is modelled), and d^r, the distance within V_f from the fitted receptacle, which
/// orders pistil, stamen and boundary-curve control points and switches the metrics off near
/// the receptacle (Sec. 4.3, "Adaptive metric"). Index space.
#include <cstdint>
#include <vector>

#include "core/mesh.h"
#include "ct/preprocess.h"

namespace anthesis::ct {

/// The voxels whose centres lie inside the closed, outward-facing mesh (index space) or within
/// `grow` voxels of it, in increasing order. A mesh outside the volume gives none.
std::vector<int64_t> voxels_of(const core::TriangleMesh& closed, const std::array<int64_t, 3>& dims, double grow = 0.0);

/// One organ label a voxel, 0 where nothing is modelled yet.
struct OrganMask {
  std::vector<uint16_t> label;
  explicit OrganMask(int64_t voxels) : label(static_cast<size_t>(voxels), 0) {}
  /// Marks `voxels` with `organ` (1-based) where no earlier organ holds them; returns how many.
  int64_t add(const std::vector<int64_t>& voxels, uint16_t organ);
  bool taken(int64_t voxel) const { return label[static_cast<size_t>(voxel)] != 0; }
};

/// The voxel nearest `index` lies in the volume and in V_f, and no organ of `mask` (may be null)
/// holds it: where rays and surfaces may go.
bool open_voxel(const Preprocessed& pre, const Vec3& index, const OrganMask* mask);

/// d^r: the shortest distance (voxels; 26-neighbour steps of their Euclidean length) within V_f
/// from the `seeds`, infinity outside V_f and where it does not reach.
std::vector<float> distance_within_foreground(const Preprocessed& pre, const std::vector<int64_t>& seeds);

}  // namespace anthesis::ct
