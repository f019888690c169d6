#pragma once
/// The level sets of the geodesic distance within the foreground V_f from a set of seed voxels,
/// as a graph (a discrete Reeb graph): the voxels whose distance falls in one band of width
/// `step` split into connected components, and a component is linked to the components of the
/// band below that it touches. Followed from the stem's cut at the volume's border, the bands
/// are the stem's and each organ's cross sections: one component along a tube, a split where
/// organs branch off, a component that grows at a head. The CT auto mode reads the stem,
/// the receptacle's top and the pistils' and stamens' shafts from it. Index space.
#include <cstdint>
#include <vector>

#include "ct/preprocess.h"

namespace anthesis::ct {

/// One connected component of one band.
struct LevelComponent {
  int level = 0;                 ///< the band: distance in [level * step, (level + 1) * step)
  int64_t voxels = 0;
  Vec3 centroid = Vec3::Zero();  ///< index space
  /// The spread of its voxels: the square roots of the scatter matrix's eigenvalues, largest
  /// first (voxels; a disc of radius r gives about r / 2 twice, a line of length L about L / 3.5).
  Vec3 spread = Vec3::Zero();
  int64_t nearest_voxel = -1;    ///< its voxel nearest the centroid (on the foreground, unlike the centroid)
  std::vector<int> below;        ///< components of band level - 1 it touches
  std::vector<int> above;        ///< components of band level + 1 that touch it
};

struct LevelGraph {
  double step = 1.0;
  std::vector<LevelComponent> components;  ///< in increasing level
  std::vector<std::vector<int>> by_level;  ///< the components of each band
  std::vector<float> distance;             ///< voxels from the seeds within V_f, a voxel (inf off V_f or unreached)
  std::vector<int32_t> component;          ///< a voxel's component, -1 off V_f, unreached or in a dropped one
  int64_t reached = 0;                     ///< V_f voxels the seeds reach
};

/// Dijkstra's geodesic distance on V_f's 26-neighbour graph (edge lengths 1, sqrt 2, sqrt 3 in
/// voxel pitches) from `seeds` (voxel indices on V_f), and its bands' components. Components of
/// fewer than `min_voxels` are dropped (noise on the foreground's rim). Throws InputError when
/// no seed lies on V_f or step is not positive.
LevelGraph level_graph(const Preprocessed& pre, const std::vector<int64_t>& seeds, double step = 1.0, int64_t min_voxels = 2);

}  // namespace anthesis::ct
