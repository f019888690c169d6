#pragma once
/// Quality triangulation of a planar polygon (CGAL's constrained Delaunay mesher).
#include <vector>

#include "core/mesh.h"

namespace anthesis::core {

struct PlanarMeshOptions {
  double max_edge = 0.1;     ///< upper bound on triangle edge length, same unit as the points
  double shape_bound = 0.125;///< CGAL's B: 0.125 bounds angles below by about 20.6 degrees
  bool seed_lattice = true;  ///< start from interior lattice points (faster, same criteria)
};

struct PlanarMesh {
  std::vector<Vec2> points;
  std::vector<Triangle> triangles;  ///< counter-clockwise in the plane
};

/// Whether the closed polygon neither crosses nor touches itself (a repeated point, a segment
/// folding back along its neighbour and two segments meeting all count); false under 3 points.
bool is_simple_polygon(const std::vector<Vec2>& loop);

/// Meshes the inside of the closed, simple polygon `outline` (either orientation) with every
/// segment of `constraints` kept as edges (their points, and the points the mesher adds on
/// them, become vertices). Throws InputError on fewer than 3 points, non-finite input or an
/// outline that is not simple.
PlanarMesh mesh_polygon(const std::vector<Vec2>& outline, const std::vector<std::vector<Vec2>>& constraints,
                        const PlanarMeshOptions& opt = {});

}  // namespace anthesis::core
