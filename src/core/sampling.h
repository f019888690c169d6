#pragma once
/// Random points on a triangle mesh, uniform by area: the samples of the surface distances by
/// which reconstructions are measured (paper 003 Sec. 6, Fig. 7), and of synthetic scans.
#include <vector>

#include "core/mesh.h"
#include "core/random.h"
#include "core/types.h"

namespace anthesis::core {

/// Points on a mesh's surface, each with the triangle it lies on and its barycentric weights.
struct SurfaceSamples {
  std::vector<Vec3> points;        ///< metres
  std::vector<int> triangles;      ///< triangle each point lies on
  std::vector<Vec3> barycentrics;  ///< weights of the triangle's corners 0, 1, 2 (sum 1)
};

/// `count` points uniform by area: a triangle chosen by cumulative area, then uniform
/// barycentrics (three draws of `rng` a point, in that order, so a seed gives the same points
/// everywhere). Throws InputError on an empty or zero-area mesh or count < 1.
SurfaceSamples sample_surface(const TriangleMesh& mesh, int count, Random& rng);

}  // namespace anthesis::core
