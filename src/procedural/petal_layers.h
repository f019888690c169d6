#pragma once
/// Private to src/procedural, not a public API (users include procedural/assembly.h): the
/// petal layers of the flower generator (paper 004, Section 3.2-3.3). Each layer's outline is
/// kept inside its collision interval (Fig. 8), narrowed until every petal stays in its own
/// wedge about the axis in every bloom state, its bud closed on the circle of Fig. 10, its
/// petals placed on the ring, and the layer checked with exact intersection tests.
#include "flower/plant.h"
#include "procedural/builder.h"

namespace anthesis::procedural::detail {

/// The petal layers in bloom state `state`, children of `receptacle` on its top at height
/// `top_y`; adds the petals to `plant`. Throws InputError when no layer holds a petal.
PetalSet build_petals(const BuildInputs& in, int receptacle, double top_y, double state, flower::Plant& plant);

}  // namespace anthesis::procedural::detail
