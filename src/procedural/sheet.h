#pragma once
/// Sheet components (petals, sepals, leaves) after paper 004, Section 3.1: two boundary curves
/// on a plane from control points drawn inside a feasible region, smoothed by B-spline
/// sampling, a central vein from head to tail, then bent into 3D along the vein.
#include <vector>

#include "core/mesh.h"
#include "core/polyline.h"
#include "core/random.h"

namespace anthesis::procedural {

struct SheetParams {
  double length = 0.04;        ///< m, base to tip along the vein
  double width = 0.025;        ///< m, at the widest point
  int control_points = 5;      ///< boundary control points a side, [3, 10] (paper 004 Fig. 2a)
  bool symmetric = true;       ///< the two sides share their control points (Fig. 2d/e)
  double widest_at = 0.6;      ///< where along the vein it is widest, fraction (0.1, 0.9)
  double base_width = 0.12;    ///< half-width at the base over half the width, [0, 1)
  double tip_sharpness = 0.5;  ///< 0 a round tip, 1 a pointed one
  double jitter = 0.08;        ///< control points move this fraction within the feasible region
  double curl = 0.0;           ///< rad, bend of the vein at the tip; > 0 toward the upper face
  double cup = 0.2;            ///< lateral curvature (paper's omega, Fig. 6): > 0 edges up, < 0 down
  double wave = 0.0;           ///< edge ruffle amplitude over the width
  double wave_count = 3.0;     ///< ruffles along the edge
  int rows = 18;               ///< mesh rows along the vein, >= 2
  int columns = 6;             ///< mesh columns on each side of the vein, >= 1
};

/// The flat outline: half-widths on the left and right of the vein, as functions of the
/// distance along it, sampled from the two B-spline boundary curves.
struct SheetOutline {
  double length = 0.0;
  std::vector<double> x;      ///< sample positions along the vein, 0 .. length
  std::vector<double> right;  ///< half-width on the +Z side at each x
  std::vector<double> left;   ///< half-width on the -Z side at each x
  double right_at(double xq) const;
  double left_at(double xq) const;
  double area() const;        ///< m^2, by the trapezoid rule
};

/// Draws the outline; throws InputError naming an out-of-range parameter.
SheetOutline sheet_outline(const SheetParams& p, core::Random& rng);

struct Sheet {
  core::TriangleMesh mesh;  ///< frame: base at the origin, vein along +X, upper face +Y, width along Z
  core::Polyline vein;      ///< the central vein after bending, base to tip
};

/// Meshes the outline (a grid that follows the boundary; the tip is one vertex) and bends it:
/// the vein follows a planar curve whose angle grows to `curl` at the tip, the cross-sections
/// bend by `cup`. UV: u across (0 at the -Z edge), v along (0 at the tip, 1 at the base).
Sheet build_sheet(const SheetOutline& outline, const SheetParams& p, core::Random& rng);

/// Checks every field of the parameters and throws InputError naming the first one outside its range.
void check_sheet_params(const SheetParams& p, const char* what);

}  // namespace anthesis::procedural
