#pragma once
/// Shape-keeping deformation by mean value geometry encoding (after Kraevoy and Sheffer 2006,
/// the encoding paper 001 deforms its petal meshes with): each vertex is stored as the mean value
/// combination of its neighbours plus an offset c_i. A deformation minimises
///   w_geo * sum_i |x_i - sum_j w_ij x_j - R_i(x) c_i|^2 + sum_k w_k |x_{v_k} - t_k|^2,
/// the offsets turned by each vertex's rotation R_i, so the code is invariant to rotation.
/// Deviation from KS06: R_i is the best rotation of the vertex's one-ring from the rest shape
/// to the previous iterate (Procrustes, as ARAP's local step) rather than the frame of its
/// normal and a neighbour's tangent: on a cupped sheet turned 90 degrees by soft boundary
/// targets of weight 0.02, the frames needed about 180 solves to come within 1% of its width,
/// the rotations 100 to come within 0.2%.
#include <vector>

#include "core/laplacian.h"
#include "core/mesh.h"

namespace anthesis::core {

/// The rest shape's code.
struct MeanValueEncoding {
  std::vector<Triangle> triangles;
  SparseMatrix weights;             ///< W: row i holds the normalised mean value weights of i's neighbours
  SparseMatrix rows;                ///< W transposed: column i lists i's neighbours and weights
  SparseMatrix laplacian;           ///< L = I - W
  SparseMatrix normal;              ///< L^T L, the shape term's matrix (kept: a fit solves with it hundreds of times)
  std::vector<Vec3> rest;           ///< the rest positions
  std::vector<Vec3> offsets;        ///< c_i = x_i - (W x)_i at rest
};

/// Encodes a connected triangle mesh (refuses an empty one or one with an isolated vertex).
MeanValueEncoding encode_mean_value(const TriangleMesh& rest);

/// A soft positional constraint.
struct SoftTarget {
  int vertex = 0;
  Vec3 position = Vec3::Zero();
  double weight = 0;                ///< w_k, against w_geo
  Vec3 axes = Vec3::Ones();         ///< the weight's factor on each coordinate (0: that coordinate is free)
};

struct MeanValueDeformOptions {
  double w_geo = 1.0;               ///< the weight of keeping the rest shape's code
  int iterations = 3;               ///< linear solves, each with the rotations of the last
};

/// The positions (starting from `start`) that best keep the code and meet the targets. Throws
/// InputError for a start of the wrong size, no target, a coordinate no target weighs on, or a
/// target out of range.
std::vector<Vec3> deform_mean_value(const MeanValueEncoding& code, const std::vector<Vec3>& start, const std::vector<SoftTarget>& targets,
                                    const MeanValueDeformOptions& opt = {});

}  // namespace anthesis::core
