#pragma once
/// Impostors: a flower far away drawn as a few textured cards instead of its organs, the far
/// end of a garden's levels of detail (issue 26).
#include "flower/plant.h"

namespace anthesis::procedural {

/// Ranges are checked by make_impostor.
struct ImpostorOptions {
  int resolution = 128;      ///< texels along the longer side of each card, [8, 2048]
  double alpha_cutoff = 0.5; ///< texels of lower coverage are cut away (glTF alphaMode MASK), (0, 1)
  int antialias = 3;         ///< samples along each axis of a texel, for soft coverage at edges, [1, 8]
};

/// The plant as three crossed cards through the middle of its bounding box: two upright ones
/// seen from the front (+Z) and the side (+X), and a level one at the height of its flowers
/// seen from above, so a card shows whichever way a game camera looks. Each is baked by the
/// renderer in parallel projection: albedo (the unlit base colour and texture) with coverage as
/// alpha, and a tangent-space normal map of the plant's surface normals, in one atlas. The
/// result is one organ (kind Other, attribute "impostor") with a double-sided alpha-masked
/// material: 12 vertices and 6 triangles, one draw call. Throws InputError on a plant without
/// triangles or options out of range.
flower::Plant make_impostor(const flower::Plant& plant, const ImpostorOptions& opt = {});

}  // namespace anthesis::procedural
