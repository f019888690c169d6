#pragma once
/// Graph and cotangent Laplacians of a triangle mesh, as Eigen sparse matrices.
#include <Eigen/SparseCore>

#include "core/mesh.h"

namespace anthesis::core {

using SparseMatrix = Eigen::SparseMatrix<double>;

/// L = D - A with unit edge weights: L(i,i) = degree, L(i,j) = -1 for each edge. Symmetric,
/// positive semi-definite, constants in its null space.
SparseMatrix uniform_laplacian(const TriangleMesh& mesh);

/// Cotangent Laplacian: L(i,j) = -(cot a_ij + cot b_ij) / 2 over the angles opposite edge ij,
/// L(i,i) = -sum_j L(i,j). Linear functions on a flat mesh lie in its null space at interior
/// vertices. Degenerate triangles contribute nothing.
SparseMatrix cotangent_laplacian(const TriangleMesh& mesh);

/// Lumped (barycentric) mass matrix: a third of the incident triangle areas on the diagonal.
SparseMatrix mass_matrix(const TriangleMesh& mesh);

}  // namespace anthesis::core
