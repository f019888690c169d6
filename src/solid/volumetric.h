#pragma once
/// The volumetric union (OpenVDB level sets): slower and approximate to half a voxel, but it
/// cannot fail on touching, coplanar or slightly self-intersecting parts.
#include <vector>

#include "core/mesh.h"

namespace anthesis::solid {

/// Every part (closed, or nearly so) to a narrow-band level set of the given voxel size, their
/// union, and its zero iso-surface as outward-oriented triangles. Throws InputError for a
/// voxel size that is not positive or a grid larger than `max_voxels_across` a side.
/// `adaptivity` in [0, 1] lets flat regions take larger triangles (OpenVDB's adaptive
/// meshing); a surface that comes out unclean is meshed again without it.
core::TriangleMesh volumetric_union(const std::vector<core::TriangleMesh>& parts, double voxel, int max_voxels_across = 4000,
                                    double adaptivity = 0.0);

}  // namespace anthesis::solid
