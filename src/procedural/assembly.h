#pragma once
/// The Flower Factory generator (paper 004, Section 3.2-3.3): components assembled into a
/// flower from a ParamSet: a stem (the receptacle's branch) with layers of leaves, a receptacle,
/// sepals, layers of petals between their closed (bud) and open states, stamens in the spiral
/// cells of the receptacle (Eq. 1) or a capitulum of florets, and a pistil. Each organ is a
/// child of the organ it grows from; organs of one layer share their mesh and texture.
#include <cstdint>
#include <vector>

#include "flower/plant.h"
#include "procedural/params.h"

namespace anthesis::procedural {

struct FlowerOptions {
  double open = -1.0;  ///< bloom state: 0 the closed bud, 1 open (Eq. 2-4 at x = open); < 0 takes flower.open
};

/// A flower; the same parameters and seed give the same plant. Throws InputError for
/// parameters that contradict each other (e.g. no petal layer with petals).
flower::Plant generate_flower(const ParamSet& params, uint64_t seed = 1, const FlowerOptions& opt = {});

struct BloomOptions {
  int frames = 0;  ///< keyframes; 0 takes animation.frame_num
  int fps = 0;     ///< 0 takes animation.fps
};

/// The closed flower with a blooming animation (Section 3.3): each petal's mesh is the closed
/// shape with one morph target to the open shape, weighted by x_t (Eq. 2), and its node turns
/// from the closed direction to the open one by slerp (Eq. 3-4); x_t follows the speed curve
/// (Eq. 5). Frame 0 is the closed flower and the last frame the open one. Stamens grow from
/// animation.stamen_growth of their size to it (a scale channel), in step with the petals.
flower::Plant generate_bloom(const ParamSet& params, uint64_t seed = 1, const BloomOptions& opt = {});

/// x_t of Eq. 5 for frames 0..frames-1: the running sum of speeds sampled on the speed curve,
/// from 0 to 1. speed_curve 0 gives constant speed, 1 a slow start and end.
std::vector<double> bloom_schedule(int frames, double speed_curve);

}  // namespace anthesis::procedural
