#include "core/sparse_solve.h"

#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "core/check.h"
#include "core/error.h"

namespace anthesis::core {

struct SymmetricSolver::Impl {
  Eigen::SimplicialLDLT<SparseMatrix> ldlt;
  // The pattern the symbolic analysis was made for (compressed column offsets and row indices).
  std::vector<SparseMatrix::StorageIndex> outer, inner;
  bool analysed = false;
};

SymmetricSolver::SymmetricSolver(const SymmetricSolverOptions& opt) : impl_(std::make_unique<Impl>()), opt_(opt) {
  require_range("symmetric_solver.pivot_tolerance", opt.pivot_tolerance, 0.0, 1.0);
  require_range("symmetric_solver.symmetry_tolerance", opt.symmetry_tolerance, 0.0, 1.0);
}
SymmetricSolver::~SymmetricSolver() = default;
// A moved-from solver is left unfactored, so its solve() refuses instead of crashing.
SymmetricSolver::SymmetricSolver(SymmetricSolver&& o) noexcept
    : impl_(std::move(o.impl_)), report_(std::exchange(o.report_, {})), opt_(o.opt_) {}
SymmetricSolver& SymmetricSolver::operator=(SymmetricSolver&& o) noexcept {
  impl_ = std::move(o.impl_);
  report_ = std::exchange(o.report_, {});
  opt_ = o.opt_;
  return *this;
}

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

FactorReport SymmetricSolver::factor(const SparseMatrix& a_in) {
  report_ = FactorReport{};
  if (a_in.rows() != a_in.cols())
    throw InputError("SymmetricSolver matrix is " + std::to_string(a_in.rows()) + " x " + std::to_string(a_in.cols()) +
                     ", not square");
  SparseMatrix a = a_in;
  a.makeCompressed();
  const Eigen::Map<const Eigen::VectorXd> values(a.valuePtr(), a.nonZeros());
  if (!values.allFinite()) throw InputError("SymmetricSolver matrix has a non-finite entry");
  const double largest = a.nonZeros() > 0 ? values.cwiseAbs().maxCoeff() : 0.0;
  if (a.nonZeros() > 0) {
    const SparseMatrix at = a.transpose();
    const SparseMatrix diff = a - at;
    const double asym = diff.nonZeros() > 0 ? Eigen::Map<const Eigen::VectorXd>(diff.valuePtr(), diff.nonZeros()).cwiseAbs().maxCoeff() : 0.0;
    if (asym > opt_.symmetry_tolerance * largest)
      throw InputError("SymmetricSolver matrix is not symmetric: max |A - A^T| = " + num(asym) + " against max |A| = " + num(largest));
  }
  report_.size = static_cast<int>(a.rows());
  report_.matrix_nonzeros = static_cast<long>(a.nonZeros());

  if (report_.size == 0) {
    report_.status = FactorStatus::ok;
    return report_;
  }
  if (!impl_) impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  const auto* op = a.outerIndexPtr();
  const auto* ip = a.innerIndexPtr();
  const bool same = m.analysed && m.outer.size() == static_cast<size_t>(a.outerSize() + 1) &&
                    m.inner.size() == static_cast<size_t>(a.nonZeros()) && std::equal(m.outer.begin(), m.outer.end(), op) &&
                    std::equal(m.inner.begin(), m.inner.end(), ip);
  if (!same) {
    m.analysed = false;
    m.ldlt.analyzePattern(a);
    m.outer.assign(op, op + a.outerSize() + 1);
    m.inner.assign(ip, ip + a.nonZeros());
    m.analysed = true;
  }
  report_.reused_analysis = same;
  m.ldlt.factorize(a);

  // Eigen stops at an exactly zero pivot (NumericalIssue) and leaves the rest of D unset.
  if (m.ldlt.info() != Eigen::Success) {
    report_.status = FactorStatus::singular;
    report_.message = "LDL^T factorisation met an exactly zero pivot";
    return report_;
  }
  report_.factor_nonzeros = static_cast<long>(m.ldlt.matrixL().nestedExpression().nonZeros());
  const Eigen::VectorXd d = m.ldlt.vectorD();
  report_.min_pivot = d.minCoeff();
  report_.max_pivot = d.maxCoeff();
  report_.negative_pivots = static_cast<int>((d.array() < 0.0).count());
  const double scale = d.cwiseAbs().maxCoeff();
  const double smallest_abs = d.cwiseAbs().minCoeff();
  if (report_.negative_pivots > 0 && -report_.min_pivot > opt_.pivot_tolerance * scale) {
    report_.status = FactorStatus::not_positive_definite;
    report_.message = std::to_string(report_.negative_pivots) + " negative pivots (smallest " + num(report_.min_pivot) +
                      "): the matrix is indefinite";
  } else if (smallest_abs <= opt_.pivot_tolerance * scale) {
    report_.status = FactorStatus::singular;
    report_.message = "smallest pivot " + num(smallest_abs) + " is at most " + num(opt_.pivot_tolerance) + " of the largest " +
                      num(scale) + ": the matrix is singular";
  } else {
    report_.status = FactorStatus::ok;
  }
  return report_;
}

void SymmetricSolver::check_rhs(Eigen::Index rows, bool finite) const {
  if (!report_.ok())
    throw InputError("SymmetricSolver::solve without a successful factor(): " +
                     (report_.message.empty() ? std::string("not factored") : report_.message));
  if (rows != report_.size)
    throw InputError("SymmetricSolver right-hand side has " + std::to_string(rows) + " rows, the matrix " + std::to_string(report_.size));
  if (!finite) throw InputError("SymmetricSolver right-hand side has a non-finite entry");
}

Eigen::MatrixXd SymmetricSolver::solve(const Eigen::MatrixXd& b) const {
  check_rhs(b.rows(), b.allFinite());
  if (report_.size == 0) return Eigen::MatrixXd(0, b.cols());
  return impl_->ldlt.solve(b);
}

Eigen::VectorXd SymmetricSolver::solve(const Eigen::VectorXd& b) const {
  check_rhs(b.rows(), b.allFinite());
  if (report_.size == 0) return Eigen::VectorXd(0);
  return impl_->ldlt.solve(b);
}

}  // namespace anthesis::core
