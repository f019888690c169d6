// Mean value geometry encoding and the deformation that keeps it.
#include "core/mean_value_deform.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/sparse_solve.h"

namespace anthesis::core {

namespace {

// Each vertex's rotation from the rest shape to `x`: the best rotation of its one-ring's edges
// (weighted Procrustes, as ARAP's local step), so the rest offsets can be turned with it.
std::vector<Eigen::Matrix3d> ring_rotations(const MeanValueEncoding& code, const std::vector<Vec3>& rest, const std::vector<Vec3>& x) {
  std::vector<Eigen::Matrix3d> out(x.size(), Eigen::Matrix3d::Identity());
  for (Eigen::Index i = 0; i < code.rows.outerSize(); ++i) {
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (SparseMatrix::InnerIterator it(code.rows, i); it; ++it) {
      const auto j = static_cast<size_t>(it.row());
      cov += it.value() * (rest[j] - rest[static_cast<size_t>(i)]) * (x[j] - x[static_cast<size_t>(i)]).transpose();
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d r = svd.matrixV() * svd.matrixU().transpose();
    if (r.determinant() < 0) {
      Eigen::Matrix3d v = svd.matrixV();
      v.col(2) *= -1;
      r = v * svd.matrixU().transpose();
    }
    out[static_cast<size_t>(i)] = r;
  }
  return out;
}

}  // namespace

MeanValueEncoding encode_mean_value(const TriangleMesh& rest) {
  rest.check("mean value encoding's rest mesh");
  if (rest.triangles.empty()) throw InputError("mean value encoding: the rest mesh has no triangles");
  const size_t n = rest.positions.size();
  MeanValueEncoding code;
  code.triangles = rest.triangles;
  // Mean value weights from each triangle's angle at a vertex: tan(alpha / 2) / |e| for both of
  // its edges there (Floater's weights, summed over the one-ring without ordering it).
  std::vector<Eigen::Triplet<double>> entries;
  std::vector<double> row_sum(n, 0.0);
  for (const Triangle& t : rest.triangles)
    for (int k = 0; k < 3; ++k) {
      const int i = t[k], j = t[(k + 1) % 3], l = t[(k + 2) % 3];
      const Vec3 a = rest.positions[static_cast<size_t>(j)] - rest.positions[static_cast<size_t>(i)];
      const Vec3 b = rest.positions[static_cast<size_t>(l)] - rest.positions[static_cast<size_t>(i)];
      const double la = std::max(a.norm(), 1e-12), lb = std::max(b.norm(), 1e-12);
      const double angle = std::atan2(a.cross(b).norm(), a.dot(b));
      const double h = std::tan(0.5 * std::clamp(angle, 0.0, M_PI - 1e-6));
      entries.emplace_back(i, j, h / la);
      entries.emplace_back(i, l, h / lb);
      row_sum[static_cast<size_t>(i)] += h / la + h / lb;
    }
  for (size_t i = 0; i < n; ++i)
    if (!(row_sum[i] > 0))
      throw InputError("mean value encoding: vertex " + std::to_string(i) + " is in no triangle with any area");
  for (auto& e : entries) e = Eigen::Triplet<double>(e.row(), e.col(), e.value() / row_sum[static_cast<size_t>(e.row())]);
  const auto size = static_cast<Eigen::Index>(n);
  code.weights.resize(size, size);
  code.weights.setFromTriplets(entries.begin(), entries.end());
  code.rows = code.weights.transpose();
  SparseMatrix identity(size, size);
  identity.setIdentity();
  code.laplacian = identity - code.weights;
  code.normal = code.laplacian.transpose() * code.laplacian;
  code.rest = rest.positions;
  // delta = x - W x, row by row.
  Eigen::MatrixXd x(size, 3);
  for (size_t i = 0; i < n; ++i) x.row(static_cast<Eigen::Index>(i)) = rest.positions[i].transpose();
  const Eigen::MatrixXd delta = x - code.weights * x;
  code.offsets.resize(n);
  for (size_t i = 0; i < n; ++i) code.offsets[i] = delta.row(static_cast<Eigen::Index>(i)).transpose();
  return code;
}

std::vector<Vec3> deform_mean_value(const MeanValueEncoding& code, const std::vector<Vec3>& start, const std::vector<SoftTarget>& targets,
                                    const MeanValueDeformOptions& opt) {
  const size_t n = code.offsets.size();
  if (start.size() != n)
    throw InputError("mean value deformation: " + std::to_string(start.size()) + " start positions for a code of " + std::to_string(n) + " vertices");
  if (targets.empty()) throw InputError("mean value deformation: no target (the shape's place would be undetermined)");
  if (!(opt.w_geo > 0) || opt.iterations < 1) throw InputError("mean value deformation: w_geo must be > 0 and iterations >= 1");
  const auto size = static_cast<Eigen::Index>(n);
  const SparseMatrix& l = code.laplacian;
  const SparseMatrix lt_l = opt.w_geo * code.normal;
  // Each coordinate's targets: the weight times that axis's factor.
  Eigen::MatrixXd fixed = Eigen::MatrixXd::Zero(size, 3);
  Eigen::MatrixXd diagonal = Eigen::MatrixXd::Zero(size, 3);
  for (const SoftTarget& t : targets) {
    if (t.vertex < 0 || t.vertex >= size || !(t.weight >= 0) || !t.position.allFinite() || !(t.axes.minCoeff() >= 0) || !t.axes.allFinite())
      throw InputError("mean value deformation: target on vertex " + std::to_string(t.vertex) + " is out of range or not finite");
    const Vec3 w = t.weight * t.axes;
    diagonal.row(t.vertex) += w.transpose();
    fixed.row(t.vertex) += w.cwiseProduct(t.position).transpose();
  }
  for (int k = 0; k < 3; ++k)
    if (!(diagonal.col(k).sum() > 0))
      throw InputError("mean value deformation: no target weighs on coordinate " + std::to_string(k) + " (its place would be undetermined)");
  // One factorisation a distinct column of weights (one when every target weighs all three alike).
  std::vector<SymmetricSolver> solvers;
  int column_solver[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    int same = -1;
    for (int j = 0; j < k; ++j)
      if (diagonal.col(j) == diagonal.col(k)) same = column_solver[j];
    if (same >= 0) {
      column_solver[k] = same;
      continue;
    }
    SparseMatrix a = lt_l;
    for (Eigen::Index i = 0; i < size; ++i)
      if (diagonal(i, k) > 0) a.coeffRef(i, i) += diagonal(i, k);
    SymmetricSolver solver;
    const FactorReport report = solver.factor(a);
    if (!report.ok()) throw InputError("mean value deformation: " + report.message);
    column_solver[k] = static_cast<int>(solvers.size());
    solvers.push_back(std::move(solver));
  }
  std::vector<Vec3> x = start;
  for (int it = 0; it < opt.iterations; ++it) {
    const std::vector<Eigen::Matrix3d> r = ring_rotations(code, code.rest, x);
    Eigen::MatrixXd b(size, 3);
    for (size_t i = 0; i < n; ++i) b.row(static_cast<Eigen::Index>(i)) = (r[i] * code.offsets[i]).transpose();
    const Eigen::MatrixXd rhs = opt.w_geo * (l.transpose() * b) + fixed;
    for (int k = 0; k < 3; ++k) {
      const Eigen::VectorXd col = solvers[static_cast<size_t>(column_solver[k])].solve(Eigen::VectorXd(rhs.col(k)));
      for (size_t i = 0; i < n; ++i) x[i][k] = col[static_cast<Eigen::Index>(i)];
    }
  }
  return x;
}

}  // namespace anthesis::core
