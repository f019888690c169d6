#pragma once
/// A sparse symmetric positive definite solver that factors once and solves many right-hand
/// sides: (L + t M) x = b for heat diffusion, Laplacian smoothing, harmonic fields, each column
/// a field.
#include <memory>
#include <string>

#include <Eigen/Core>

#include "core/laplacian.h"

namespace anthesis::core {

struct SymmetricSolverOptions {
  /// A pivot of the LDL^T factorisation at or below this times the largest pivot counts as zero:
  /// the matrix is taken as singular. Round-off leaves the zero pivot of a closed mesh's
  /// Laplacian near n * 1e-16 of the largest (4e-12, of either sign, at 41k vertices), while
  /// L + t M on a unit sphere keeps its smallest pivot near 3.5 t of the largest.
  double pivot_tolerance = 1e-10;
  /// The largest |A - A^T| entry allowed, relative to the largest |A| entry; a matrix less
  /// symmetric than that is refused (the factorisation reads the lower triangle only).
  double symmetry_tolerance = 1e-12;
};

enum class FactorStatus {
  ok,                     ///< positive definite: solve() may be called
  not_factored,           ///< factor() has not been called
  singular,               ///< a pivot is zero within the tolerance (semidefinite or rank deficient)
  not_positive_definite,  ///< a pivot is negative: the matrix is indefinite
};

/// What factor() found, with the figures that decided it.
struct FactorReport {
  FactorStatus status = FactorStatus::not_factored;
  int size = 0;                 ///< rows (= columns) of the matrix
  long matrix_nonzeros = 0;     ///< stored entries of the matrix given
  long factor_nonzeros = 0;     ///< entries of the factor L (fill-in after the AMD ordering)
  double min_pivot = 0.0;       ///< smallest diagonal entry of D in A = P^T L D L^T P
  double max_pivot = 0.0;       ///< largest diagonal entry of D
  int negative_pivots = 0;      ///< count of negative entries of D (the matrix's negative eigenvalues)
  bool reused_analysis = false; ///< the sparsity pattern was that of the last factor(), so its ordering was kept
  std::string message;          ///< one line for a log: why the status is not ok

  bool ok() const { return status == FactorStatus::ok; }
};

/// Sparse LDL^T (Eigen's SimplicialLDLT with an AMD ordering) kept for many solves. A second
/// factor() of a matrix with the same sparsity pattern reuses the symbolic analysis.
/// Eigen's solver rather than CHOLMOD: on cotangent Laplacians of 41k-50k vertices CHOLMOD's
/// supernodal factorisation ran from 1.8x slower to 1.25x faster; it pulls ahead (3.2x) only near
/// 160k vertices (docs/NOTES.md, "Numerics"). The backend is private to the .cpp file.
class SymmetricSolver {
 public:
  explicit SymmetricSolver(const SymmetricSolverOptions& opt = {});
  ~SymmetricSolver();
  SymmetricSolver(SymmetricSolver&&) noexcept;
  SymmetricSolver& operator=(SymmetricSolver&&) noexcept;

  /// Factors `a`. Throws InputError when `a` is not square, not symmetric or not finite; an
  /// indefinite or singular `a` is reported in the result, and solve() then refuses.
  FactorReport factor(const SparseMatrix& a);
  /// x with A x = b. Throws InputError when b has the wrong size or is not finite, or when the
  /// last factor() did not succeed.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  /// One solve a column of `b`.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const;
  /// An Eigen expression or fixed-size vector: evaluated, then solved as a vector when it has
  /// one column at compile time, else as a matrix (the two overloads above would be ambiguous).
  template <typename Derived>
  auto solve(const Eigen::MatrixBase<Derived>& b) const {
    if constexpr (Derived::ColsAtCompileTime == 1)
      return solve(Eigen::VectorXd(b));
    else
      return solve(Eigen::MatrixXd(b));
  }

  const FactorReport& report() const { return report_; }
  bool ok() const { return report_.ok(); }

 private:
  void check_rhs(Eigen::Index rows, bool finite) const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
  FactorReport report_;
  SymmetricSolverOptions opt_;
};

}  // namespace anthesis::core
