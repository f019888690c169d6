#pragma once
/// The volumetric union (OpenVDB level sets): slower and approximate to half a voxel, but it
/// cannot fail on touching, coplanar or slightly self-intersecting parts.
#include <vector>

#include "core/mesh.h"

namespace anthesis::solid {

/// Every part (closed, or nearly so) to a narrow-band level set of the given voxel size, their
/// union, and its zero iso-surface as outward-oriented triangles. Throws InputError for a
/// voxel size that is not positive or a grid larger than `max_voxels_across` a side.
core::TriangleMesh volumetric_union(const std::vector<core::TriangleMesh>& parts, double voxel, int max_voxels_across = 4000);

}  // namespace anthesis::solid
