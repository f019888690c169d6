#pragma once
/// A floral diagram drawn as botanists draw one: a plan of the flower seen from above, the
/// mother axis at the top, each ring in order from the outside in (calyx, corolla, androecium)
/// and the gynoecium at the centre, each member a symbol at its own azimuth: sepals and petals
/// as crescents (sepals keeled), stamens as two-lobed anthers, the pistil as a circle divided
/// into its carpels.
#include "core/image.h"
#include "structure/floral_diagram.h"

namespace anthesis::structure {

/// The diagram on a square image of `size` pixels (an off-white ground, sRGB). Throws
/// InputError when the diagram fails check() or size is outside [64, 8192].
core::Image draw_floral_diagram(const FloralDiagram& d, int size = 640);

}  // namespace anthesis::structure
