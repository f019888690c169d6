#pragma once
/// Thin sheets (petals, sepals, leaves) into closed solids: the petal inflation of paper 002,
/// Fig. 8, on triangle meshes.
#include "core/mesh.h"

namespace anthesis::solid {

struct InflateOptions {
  double ratio = 1.0;         ///< the paper's r: thickness grows with it (0.5 thin ... 6 fat)
  int smooth_iterations = 8;  ///< Laplacian smoothing of the thickness, boundary fixed
  /// Smallest wall, in the mesh's units: every point of the solid is at least this thick, the
  /// rim included (0 lets the two faces meet in a knife edge, as the paper does).
  double min_thickness = 0.0;
  /// Smoothing passes over the offset directions (vertex normals averaged with their
  /// neighbours'): a wall thicker than the sheet's curvature radius (a small, cupped petal
  /// printed at a 0.8 mm floor) would otherwise fold through itself.
  int normal_smoothing = 0;
};

/// Offsets the sheet to both sides into a closed, outward-oriented solid. Fig. 8 on a B-spline
/// surface moves each control point by dis = Length[i] / maxLen * maxDiff * tent(v) along the
/// normal, maxDiff = diagonal / 40 * r; across an iso-curve of length 2h, tent(v) is d / h for a
/// point at distance d from the boundary, so dis = maxDiff * d / d_max, with d_max the largest
/// distance to the boundary. That form needs no parametrisation, so it applies to any sheet
/// mesh: d is measured along the mesh's edges (Dijkstra from the boundary). Top and bottom
/// share the boundary (min_thickness 0) or are joined by a rim strip. A mesh without boundary is
/// returned welded but otherwise unchanged.
core::TriangleMesh inflate_sheet(const core::TriangleMesh& sheet, const InflateOptions& opt = {});

}  // namespace anthesis::solid
