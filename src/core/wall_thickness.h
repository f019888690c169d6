#pragma once
/// How thick a closed mesh's walls are: from points sampled on the surface, a ray goes inward
/// along the surface normal to the far side (the shape diameter along the normal, one ray a
/// point), counted where the far side faces back within 60 degrees: a ray that meets a face at
/// a slant has crossed a concave crease, not a wall. A printer's nozzle sets the thinnest wall
/// that prints; walls under it vanish.
#include <cstdint>
#include <vector>

#include "core/mesh.h"

namespace anthesis::core {

struct WallThicknessOptions {
  int samples = 20000;  ///< surface points, uniform by area
  uint64_t seed = 1;
};

struct WallThickness {
  std::vector<double> thickness;  ///< one a sample whose ray found the far side, ascending, mesh units
  int samples = 0;                ///< points cast from (rays that found nothing are left out)

  bool empty() const { return thickness.empty(); }
  double thinnest() const { return empty() ? 0.0 : thickness.front(); }
  /// The thickness that a fraction `q` in [0,1] of the measured surface is under.
  double quantile(double q) const;
  /// The share of the measured surface on walls thinner than `t`.
  double fraction_below(double t) const;
};

/// Wall thickness of an outward-oriented closed mesh (a printable solid). Throws InputError on
/// an empty mesh or samples < 1.
WallThickness wall_thickness(const TriangleMesh& mesh, const WallThicknessOptions& opt = {});

}  // namespace anthesis::core
