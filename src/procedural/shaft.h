#pragma once
/// Shaft components after paper 004, Section 3.1: a tube along a parametric curve (diameter,
/// length, curve) and an ellipsoid (three diameters), with a small random fluctuation of the
/// vertices. Stems, filaments with anthers, styles with stigmas.
#include "core/mesh.h"
#include "core/polyline.h"
#include "core/random.h"

namespace anthesis::procedural {

struct TubeParams {
  double length = 0.01;        ///< m, along the curve
  double base_radius = 0.0005; ///< m
  double tip_radius = 0.0004;  ///< m
  double bend = 0.0;           ///< rad, how far the curve turns from +Y toward +X by the tip
  int rings = 12;              ///< rings along the curve, >= 2
  int segments = 10;           ///< vertices around, >= 3
  double fluctuation = 0.0;    ///< random radial noise over the radius (paper's random function)
};

struct Tube {
  core::TriangleMesh mesh;   ///< closed, starts at the origin heading +Y
  core::Polyline axis;       ///< the centreline
  core::Vec3 tip;            ///< end of the centreline
  core::Vec3 tip_direction;  ///< unit tangent at the end
};

/// A closed tube along a planar arc in the XY plane. Throws InputError on bad parameters.
Tube build_tube(const TubeParams& p, core::Random& rng, const char* what = "tube");

/// A closed ellipsoid with diameters `d` (m) whose +Y axis is turned onto `axis` and whose
/// centre is `center`; vertices fluctuate radially by `fluctuation` of their radius.
core::TriangleMesh oriented_ellipsoid(const core::Vec3& diameters, const core::Vec3& center, const core::Vec3& axis,
                                      double fluctuation, core::Random& rng, int rings = 10, int segments = 14);

}  // namespace anthesis::procedural
