#pragma once
/// Which of two neighbouring petals is in front (paper 001, Sec. 4.5, Fig. 8): where their
/// outlines meet at a valley, the petal whose silhouette runs on smoothly into the trace toward
/// o (tangents nearest opposite) owns that edge and is the visible one; the other is cut there.
/// Each contour point gets a weight: 1 where the petal is seen, falling to 0 along an edge it
/// does not own, with the distance to its nearest visible point.
#include <vector>

#include "photo/petals.h"

namespace anthesis::photo {

struct OcclusionOptions {
  double tangent_reach = 0.05;  ///< tangents from points this fraction of the flower's radius from the valley
  double falloff = 0.08;        ///< an occluded point's weight is exp(-(d / (this * radius))^2), d to its nearest visible point
};

/// The two petals meeting at a valley and which is in front.
struct Junction {
  int valley = 0;
  int front = -1;             ///< petal index
  int back = -1;
  double front_turn = 0;      ///< u . t of the front petal: its silhouette's outgoing tangent against the trace's (-1: smooth)
  double back_turn = 0;
};

struct Occlusion {
  std::vector<Junction> junctions;        ///< one a valley, in order
  std::vector<std::vector<double>> weights;  ///< per petal, per point of its contour, in [0, 1]
  std::vector<int> hidden_sides;          ///< per petal: how many of its two sides a neighbour covers (0-2)
};

/// The occlusion at each valley of a partition with at least 2 petals (none otherwise).
Occlusion detect_occlusion(const Partition& p, const OcclusionOptions& opt = {});

}  // namespace anthesis::photo
