#pragma once
/// Which organ each triangle of a solid came from, for a print in colour: the union keeps no
/// record of its operands, so each triangle takes the organ whose surface is nearest its centre.
#include <vector>

#include "core/mesh.h"
#include "flower/plant.h"

namespace anthesis::solid {

/// For each triangle of `solid_mm` (make_solid's mesh of `plant` at print `scale`), the index
/// of the organ nearest its centroid. Struts and contact balls take the organ they touch.
std::vector<int> triangle_organs(const flower::Plant& plant, const core::TriangleMesh& solid_mm, double scale);

}  // namespace anthesis::solid
