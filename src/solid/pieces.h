#pragma once
// Private to src/solid: each organ as closed pieces in millimetres at print scale (sheets
// inflated, tubes capped and thickened, many-piece organs united as one level set first).
#include <vector>

#include "core/mesh.h"
#include "core/progress.h"
#include "flower/plant.h"
#include "solid/solid.h"

namespace anthesis::solid::detail {

struct OrganPieces {
  std::vector<std::vector<core::TriangleMesh>> pieces;  ///< an organ's closed pieces, mm
  int volumetric_organs = 0;                            ///< organs united as a level set first
};

/// The pieces of every organ of `plant`, built in parallel; `to_mm` takes plant units to
/// millimetres at print scale. Reports each organ done to `progress`.
OrganPieces organ_pieces(const flower::Plant& plant, const SolidOptions& opt, const core::Mat4& to_mm, const core::Progress& progress);

}  // namespace anthesis::solid::detail
