#pragma once
/// Unconstrained minimisation (L-BFGS) and nonlinear least squares (Levenberg-Marquardt over
/// residual blocks, with robust losses).
///
/// Both run on Ceres Solver 2.1 (Agarwal, Mierle et al.), kept inside optimize.cpp. Ceres was
/// chosen over LBFGSpp with Eigen's unsupported LevenbergMarquardt because the scan pipeline's
/// non-rigid registration has thousands of unknowns in small residual blocks (a few parameters
/// each): Ceres builds the sparse Jacobian from the blocks, solves with sparse normal Cholesky
/// and applies robust losses per block, where Eigen's LevenbergMarquardt wants one dense
/// functor (or a hand-built sparse Jacobian) and has no robust loss. Ceres also brings the
/// L-BFGS with a Wolfe line search (GradientProblemSolver), so one library serves the photo
/// and CT pipelines' small dense fits as well. docs/NOTES.md, "Numerics", has the rest.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace anthesis::core {

/// f(x); writes the gradient into `grad` (sized like x) and returns the value. The callback may
/// throw: the minimiser stops and the exception reaches the caller.
using ObjectiveFn = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd& grad)>;

/// Called after each iteration with its number and the objective (or cost); return false to stop.
using IterationFn = std::function<bool(int iteration, double value)>;

struct LbfgsOptions {
  int max_iterations = 1000;          ///< iterations (each one line search)
  int memory = 20;                    ///< correction pairs kept (m of Nocedal and Wright, Alg. 7.5)
  double gradient_tolerance = 1e-10;  ///< converged when max_i |grad_i| is at most this (objective units per x unit)
  double function_tolerance = 1e-14;  ///< converged when |f change| is at most this times |f|
  double parameter_tolerance = 1e-14; ///< converged when |step| is at most this times (|x| + this)
  IterationFn callback;               ///< optional: told each iteration, may stop the search
};

struct MinimizeResult {
  Eigen::VectorXd x;           ///< the best point found
  double value = 0.0;          ///< f(x)
  double initial_value = 0.0;  ///< f(x0)
  int iterations = 0;          ///< iterations made
  int evaluations = 0;         ///< calls of f
  bool converged = false;      ///< a tolerance was met (not the iteration limit, a failure or the callback)
  double gradient_norm = 0.0;  ///< max_i |grad_i| at x
  std::string message;         ///< why the search stopped
};

/// Minimises f from x0 by L-BFGS with a Wolfe line search. Throws InputError when x0 is empty
/// or not finite, or an option is out of range; a search that fails (f not finite at x0, no
/// descent) is reported in the result.
MinimizeResult minimize_lbfgs(const ObjectiveFn& f, Eigen::VectorXd x0, const LbfgsOptions& opt = {});

/// A robust loss rho(s) of the squared norm s of a residual block (Triggs et al., "Bundle
/// adjustment: a modern synthesis", 2000, Sec. 3.3): quadratic below `scale`, flatter above.
struct RobustLoss {
  enum class Kind {
    none,    ///< rho(s) = s: plain least squares
    huber,   ///< s below scale^2, 2 scale sqrt(s) - scale^2 above: linear tails
    soft_l1, ///< 2 scale^2 (sqrt(1 + s / scale^2) - 1): a smooth Huber
    cauchy,  ///< scale^2 log(1 + s / scale^2): outliers have almost no pull
  };
  Kind kind = Kind::none;
  double scale = 1.0;  ///< residual size where the loss leaves the quadratic, in the residuals' units
};

/// Residuals of a block and, where asked, their Jacobians: `params[i]` holds the i-th parameter
/// block of the residual block; `jacobians` is null when only residuals are wanted, and
/// `jacobians[i]`, when not null, is the row-major (residuals x size of block i) matrix of
/// d residual / d params[i]. Returns false when the residuals cannot be computed at `params`
/// (the solver then tries a shorter step). May throw: the solve stops and rethrows.
using ResidualFn = std::function<bool(const double* const* params, double* residuals, double** jacobians)>;

enum class Derivatives {
  analytic,          ///< the callback fills `jacobians`
  central_difference ///< the callback only computes residuals; Jacobians by central differences
};

enum class LinearSolver {
  automatic,              ///< dense QR up to 200 free parameters, sparse normal Cholesky above
  dense_qr,               ///< small dense problems
  sparse_normal_cholesky  ///< large problems with sparse Jacobians (SuiteSparse CHOLMOD inside Ceres)
};

struct LeastSquaresOptions {
  int max_iterations = 100;           ///< Levenberg-Marquardt iterations
  double function_tolerance = 1e-12;  ///< converged when |cost change| is at most this times the cost
  double gradient_tolerance = 1e-14;  ///< converged when max_i |gradient_i| is at most this (cost units per parameter unit)
  double parameter_tolerance = 1e-12; ///< converged when |step| is at most this times (|x| + this)
  LinearSolver linear_solver = LinearSolver::automatic;  ///< the solver of each step's normal equations
  /// Threads evaluating residuals. One is the default: with more, the sums of the gradient are
  /// taken in a varying order and the result may change in its last bits.
  int threads = 1;
  IterationFn callback;               ///< optional: told each iteration and the cost, may stop the solve
};

struct LeastSquaresResult {
  double initial_cost = 0.0;  ///< cost at the start: 1/2 sum_blocks rho(|r_block|^2)
  double final_cost = 0.0;    ///< cost at the end, same form
  int iterations = 0;         ///< iterations made (successful or not)
  bool converged = false;     ///< a tolerance was met (not the iteration limit, a failure or the callback)
  int residuals = 0;          ///< scalar residuals
  int parameters = 0;         ///< free scalar parameters (constant blocks excluded)
  std::string message;        ///< why the solve stopped
};

/// Nonlinear least squares over parameter blocks (the caller's arrays, updated in place by
/// solve()) and residual blocks that each read some of them: min 1/2 sum rho_k(|r_k(x)|^2).
class LeastSquaresProblem {
 public:
  LeastSquaresProblem();
  ~LeastSquaresProblem();
  LeastSquaresProblem(LeastSquaresProblem&&) noexcept;
  LeastSquaresProblem& operator=(LeastSquaresProblem&&) noexcept;

  /// Adds `size` doubles at `values` as one block and returns its index. The array must outlive
  /// the problem and overlap no other block. Throws InputError on a null pointer, size < 1 or an
  /// overlap.
  int add_parameter_block(double* values, int size);
  /// Keeps a block at its value during solve().
  void set_constant(int block);
  /// Bounds one entry of a block: lower <= values[index] <= upper (either may be infinite).
  void set_bounds(int block, int index, double lower, double upper);
  /// Adds a block of `residuals` residuals over the listed parameter blocks (each once) and returns
  /// its index. Throws InputError on a count < 1, an unknown or repeated block, an empty callback
  /// or a loss scale that is not positive.
  int add_residual_block(int residuals, std::vector<int> blocks, ResidualFn fn, const RobustLoss& loss = {},
                         Derivatives derivatives = Derivatives::analytic);

  /// Runs Levenberg-Marquardt from the current values, leaving the best found in the arrays.
  /// Throws InputError when a value is not finite or outside its bounds, or an option is out of
  /// range; a solve that cannot proceed is reported in the result.
  LeastSquaresResult solve(const LeastSquaresOptions& opt = {});

  int parameter_block_count() const;
  int residual_block_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace anthesis::core
