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

/// A sheet (open or not, crossing itself or not) thickened to a solid: the surface at
/// `half_thickness` from it (OpenVDB's unsigned distance field of the sheet's triangles, meshed
/// at that distance), its inward shells (pockets the sheet encloses) dropped. The fallback
/// for a sheet that Fig. 8's inflation cannot thicken without crossings (a crumpled petal
/// that already crosses itself). Throws InputError as volumetric_union does.
core::TriangleMesh thickened_sheet(const core::TriangleMesh& sheet, double half_thickness, double voxel, int max_voxels_across = 4000);

}  // namespace anthesis::solid
