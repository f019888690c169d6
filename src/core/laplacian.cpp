#include "core/laplacian.h"

#include <cmath>
#include <vector>

#include "core/mesh_edges.h"

namespace anthesis::core {

namespace {
SparseMatrix assemble(int n, const std::vector<Eigen::Triplet<double>>& off_diagonal) {
  std::vector<Eigen::Triplet<double>> t = off_diagonal;
  std::vector<double> diag(n, 0.0);
  for (const auto& e : off_diagonal) diag[e.row()] -= e.value();
  for (int i = 0; i < n; ++i) t.emplace_back(i, i, diag[i]);
  SparseMatrix L(n, n);
  L.setFromTriplets(t.begin(), t.end());
  return L;
}
}  // namespace

SparseMatrix uniform_laplacian(const TriangleMesh& mesh) {
  std::vector<Eigen::Triplet<double>> t;
  for (const Edge& e : mesh_edges(mesh)) {
    t.emplace_back(e.a, e.b, -1.0);
    t.emplace_back(e.b, e.a, -1.0);
  }
  return assemble(mesh.vertex_count(), t);
}

SparseMatrix cotangent_laplacian(const TriangleMesh& mesh) {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(mesh.triangles.size() * 6);
  for (const Triangle& f : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int i = f[k], j = f[(k + 1) % 3], o = f[(k + 2) % 3];
      const Vec3 a = mesh.positions[i] - mesh.positions[o];
      const Vec3 b = mesh.positions[j] - mesh.positions[o];
      const double s = a.cross(b).norm();
      if (s <= 1e-300) continue;
      const double w = 0.5 * a.dot(b) / s;  // half the cotangent of the angle at o
      t.emplace_back(i, j, -w);
      t.emplace_back(j, i, -w);
    }
  }
  return assemble(mesh.vertex_count(), t);
}

SparseMatrix mass_matrix(const TriangleMesh& mesh) {
  std::vector<Eigen::Triplet<double>> t;
  for (int f = 0; f < mesh.triangle_count(); ++f) {
    const double a = mesh.triangle_area(f) / 3.0;
    for (int v : mesh.triangles[f]) t.emplace_back(v, v, a);
  }
  SparseMatrix M(mesh.vertex_count(), mesh.vertex_count());
  M.setFromTriplets(t.begin(), t.end());
  return M;
}

}  // namespace anthesis::core
