#pragma once
/// A plant at one moment of its animation: what a frame of the bloom shows.
#include "flower/plant.h"

namespace anthesis::flower {

/// The plant as animation `index` shows it at `seconds` (clamped to its first and last key):
/// every channel sampled (linearly, rotations by slerp) into its organ's transform, morph
/// weights added into the meshes (the targets removed), and no animations left. Without
/// animations, the plant as it is with its rest weights baked. Throws InputError on an index
/// out of range or a time that is not finite.
Plant posed_at(const Plant& plant, double seconds, int index = 0);

}  // namespace anthesis::flower
