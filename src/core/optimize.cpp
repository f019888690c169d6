#include "core/optimize.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <utility>

#include "core/check.h"
#include "core/error.h"

namespace anthesis::core {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The stopping rules and silence both of Ceres' solvers take from our options.
template <class CeresOptions, class Options>
void set_stops(CeresOptions& o, const Options& opt, ceres::IterationCallback* callback) {
  o.max_num_iterations = opt.max_iterations;
  o.gradient_tolerance = opt.gradient_tolerance;
  o.function_tolerance = opt.function_tolerance;
  o.parameter_tolerance = opt.parameter_tolerance;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.callbacks.push_back(callback);
}

// Ceres logs through glog, which writes to stderr until a program calls InitGoogleLogging
// (Ceres warns, for one, on each residual block that evaluates to NaN during a line search).
// Everything it would say is in the solver's summary, which the results carry, so only fatal
// messages are let through. Anthesis has no other user of glog.
void quiet_glog() {
  static std::once_flag once;
  std::call_once(once, [] { FLAGS_minloglevel = google::GLOG_FATAL; });
}

// What the callbacks share with the solve: the first exception a user callback threw (the solve
// then stops and it is rethrown, rather than unwinding through Ceres), and a stop request.
struct CallbackState {
  std::exception_ptr error;
  bool stopped = false;
  int evaluations = 0;
};

class Objective final : public ceres::FirstOrderFunction {
 public:
  Objective(const ObjectiveFn& f, int n, CallbackState& state) : f_(f), n_(n), state_(state), x_(n), grad_(n) {}

  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    if (state_.error) return false;
    ++state_.evaluations;
    try {
      x_ = Eigen::Map<const Eigen::VectorXd>(x, n_);
      grad_.setZero(n_);
      const double v = f_(x_, grad_);
      if (grad_.size() != n_)
        throw InputError("minimize_lbfgs: the objective resized its gradient to " + std::to_string(grad_.size()) + " from " +
                         std::to_string(n_));
      *cost = v;
      if (gradient) Eigen::Map<Eigen::VectorXd>(gradient, n_) = grad_;
      return std::isfinite(v) && grad_.allFinite();
    } catch (...) {
      state_.error = std::current_exception();
      return false;
    }
  }
  int NumParameters() const override { return n_; }

 private:
  const ObjectiveFn& f_;
  int n_;
  CallbackState& state_;
  mutable Eigen::VectorXd x_, grad_;
};

class Callback final : public ceres::IterationCallback {
 public:
  Callback(const IterationFn& fn, CallbackState& state) : fn_(fn), state_(state) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (state_.error) return ceres::SOLVER_ABORT;
    if (fn_) {
      bool go = true;
      try {
        go = fn_(s.iteration, s.cost);
      } catch (...) {
        state_.error = std::current_exception();
        return ceres::SOLVER_ABORT;
      }
      if (!go) {
        state_.stopped = true;
        return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
      }
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const IterationFn& fn_;
  CallbackState& state_;
};

}  // namespace

MinimizeResult minimize_lbfgs(const ObjectiveFn& f, Eigen::VectorXd x0, const LbfgsOptions& opt) {
  if (!f) throw InputError("minimize_lbfgs: the objective callback is empty");
  if (x0.size() == 0) throw InputError("minimize_lbfgs: x0 is empty");
  if (!x0.allFinite()) throw InputError("minimize_lbfgs: x0 has a non-finite entry");
  require_range("lbfgs.max_iterations", opt.max_iterations, 0, std::numeric_limits<int>::max());
  require_range("lbfgs.memory", opt.memory, 1, 1000);
  require_range("lbfgs.gradient_tolerance", opt.gradient_tolerance, 0.0, kInf);
  require_range("lbfgs.function_tolerance", opt.function_tolerance, 0.0, kInf);
  require_range("lbfgs.parameter_tolerance", opt.parameter_tolerance, 0.0, kInf);
  quiet_glog();

  CallbackState state;
  Callback callback(opt.callback, state);
  ceres::GradientProblem problem(new Objective(f, static_cast<int>(x0.size()), state));
  ceres::GradientProblemSolver::Options o;
  o.line_search_direction_type = ceres::LBFGS;
  o.line_search_type = ceres::WOLFE;
  o.max_lbfgs_rank = opt.memory;
  // H0 = (s^T y / y^T y) I at each iteration (Nocedal and Wright, 2nd ed., Eq. 7.20): without it
  // Ceres starts from H0 = I, and the 10-D Rosenbrock function takes over 1000 iterations, not 80.
  o.use_approximate_eigenvalue_bfgs_scaling = true;
  set_stops(o, opt, &callback);

  MinimizeResult r;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(o, problem, x0.data(), &summary);  // x0 becomes the point found
  if (state.error) std::rethrow_exception(state.error);

  r.x = std::move(x0);
  r.initial_value = summary.initial_cost;
  r.value = summary.final_cost;
  r.iterations = summary.iterations.empty() ? 0 : static_cast<int>(summary.iterations.size()) - 1;
  r.evaluations = state.evaluations;
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  r.message = state.stopped ? "stopped by the callback" : summary.message;
  if (summary.iterations.empty()) {  // f failed at x0: nothing was evaluated that can be trusted
    r.value = r.initial_value = std::numeric_limits<double>::quiet_NaN();
    r.gradient_norm = kInf;
  } else {
    r.gradient_norm = summary.iterations.back().gradient_max_norm;
  }
  return r;
}

// ---- least squares ------------------------------------------------------------------------

namespace {

struct ParameterBlock {
  double* values = nullptr;
  int size = 0;
  bool constant = false;
  std::vector<std::pair<int, std::pair<double, double>>> bounds;  // (index, (lower, upper))
};

struct ResidualBlock {
  int residuals = 0;
  std::vector<int> blocks;
  ResidualFn fn;
  RobustLoss loss;
  Derivatives derivatives = Derivatives::analytic;
};

class AnalyticCost final : public ceres::CostFunction {
 public:
  AnalyticCost(const ResidualBlock& spec, const std::vector<ParameterBlock>& blocks, CallbackState& state)
      : fn_(spec.fn), state_(state) {
    set_num_residuals(spec.residuals);
    for (int b : spec.blocks) mutable_parameter_block_sizes()->push_back(blocks[b].size);
  }
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    if (state_.error) return false;
    try {
      return fn_(params, residuals, jacobians);
    } catch (...) {
      state_.error = std::current_exception();
      return false;
    }
  }

 private:
  const ResidualFn& fn_;
  CallbackState& state_;
};

struct ResidualOnly {
  const ResidualFn* fn;
  CallbackState* state;
  bool operator()(double const* const* params, double* residuals) const {
    if (state->error) return false;
    try {
      return (*fn)(params, residuals, nullptr);
    } catch (...) {
      state->error = std::current_exception();
      return false;
    }
  }
};

ceres::LossFunction* make_loss(const RobustLoss& l) {
  switch (l.kind) {
    case RobustLoss::Kind::none: return nullptr;
    case RobustLoss::Kind::huber: return new ceres::HuberLoss(l.scale);
    case RobustLoss::Kind::soft_l1: return new ceres::SoftLOneLoss(l.scale);
    case RobustLoss::Kind::cauchy: return new ceres::CauchyLoss(l.scale);
  }
  return nullptr;
}

}  // namespace

struct LeastSquaresProblem::Impl {
  std::vector<ParameterBlock> blocks;
  std::vector<ResidualBlock> residuals;
  std::map<const double*, int> by_start;  // blocks by their first value, to refuse overlaps

  const ParameterBlock& block(int b, const char* what) const {
    if (b < 0 || b >= static_cast<int>(blocks.size()))
      throw InputError(std::string("LeastSquaresProblem::") + what + ": parameter block " + std::to_string(b) + " is outside [0, " +
                       std::to_string(static_cast<int>(blocks.size()) - 1) + "]");
    return blocks[b];
  }
};

LeastSquaresProblem::LeastSquaresProblem() : impl_(std::make_unique<Impl>()) {}
LeastSquaresProblem::~LeastSquaresProblem() = default;
LeastSquaresProblem::LeastSquaresProblem(LeastSquaresProblem&& o) noexcept
    : impl_(std::exchange(o.impl_, std::make_unique<Impl>())) {}
LeastSquaresProblem& LeastSquaresProblem::operator=(LeastSquaresProblem&& o) noexcept {
  impl_ = std::exchange(o.impl_, std::make_unique<Impl>());
  return *this;
}

int LeastSquaresProblem::parameter_block_count() const { return static_cast<int>(impl_->blocks.size()); }
int LeastSquaresProblem::residual_block_count() const { return static_cast<int>(impl_->residuals.size()); }

int LeastSquaresProblem::add_parameter_block(double* values, int size) {
  if (!values) throw InputError("LeastSquaresProblem::add_parameter_block: values is null");
  if (size < 1) throw InputError("LeastSquaresProblem::add_parameter_block: size = " + std::to_string(size) + " is below 1");
  Impl& m = *impl_;
  // Ceres aborts the process on overlapping blocks; refuse them here instead.
  auto next = m.by_start.lower_bound(values);
  if (next != m.by_start.end() && next->first == values && m.blocks[next->second].size == size) return next->second;
  const auto overlap = [&](int b) {
    const ParameterBlock& p = m.blocks[b];
    return p.values < values + size && values < p.values + p.size;
  };
  if ((next != m.by_start.end() && overlap(next->second)) || (next != m.by_start.begin() && overlap(std::prev(next)->second)))
    throw InputError("LeastSquaresProblem::add_parameter_block: the " + std::to_string(size) +
                     " values overlap a block added before");
  const int index = static_cast<int>(m.blocks.size());
  m.blocks.push_back({values, size, false, {}});
  m.by_start.emplace(values, index);
  return index;
}

void LeastSquaresProblem::set_constant(int block) {
  impl_->block(block, "set_constant");
  impl_->blocks[block].constant = true;
}

void LeastSquaresProblem::set_bounds(int block, int index, double lower, double upper) {
  const ParameterBlock& p = impl_->block(block, "set_bounds");
  if (index < 0 || index >= p.size)
    throw InputError("LeastSquaresProblem::set_bounds: index = " + std::to_string(index) + " is outside [0, " +
                     std::to_string(p.size - 1) + "] of block " + std::to_string(block));
  if (std::isnan(lower) || std::isnan(upper) || !(lower <= upper))
    throw InputError("LeastSquaresProblem::set_bounds: [" + std::to_string(lower) + ", " + std::to_string(upper) + "] of block " +
                     std::to_string(block) + " is not an interval");
  impl_->blocks[block].bounds.push_back({index, {lower, upper}});
}

int LeastSquaresProblem::add_residual_block(int residuals, std::vector<int> blocks, ResidualFn fn, const RobustLoss& loss,
                                            Derivatives derivatives) {
  Impl& m = *impl_;
  const std::string where = "LeastSquaresProblem::add_residual_block " + std::to_string(m.residuals.size());
  if (residuals < 1) throw InputError(where + ": residuals = " + std::to_string(residuals) + " is below 1");
  if (blocks.empty()) throw InputError(where + ": no parameter blocks");
  if (!fn) throw InputError(where + ": the residual callback is empty");
  for (size_t i = 0; i < blocks.size(); ++i) {
    m.block(blocks[i], "add_residual_block");
    for (size_t j = 0; j < i; ++j)
      if (blocks[j] == blocks[i]) throw InputError(where + ": parameter block " + std::to_string(blocks[i]) + " is listed twice");
  }
  if (loss.kind != RobustLoss::Kind::none && !(loss.scale > 0.0 && std::isfinite(loss.scale)))
    throw InputError(where + ": loss scale = " + std::to_string(loss.scale) + " is not positive and finite");
  const int index = static_cast<int>(m.residuals.size());
  m.residuals.push_back({residuals, std::move(blocks), std::move(fn), loss, derivatives});
  return index;
}

LeastSquaresResult LeastSquaresProblem::solve(const LeastSquaresOptions& opt) {
  require_range("least_squares.max_iterations", opt.max_iterations, 0, std::numeric_limits<int>::max());
  require_range("least_squares.threads", opt.threads, 1, 256);
  require_range("least_squares.function_tolerance", opt.function_tolerance, 0.0, kInf);
  require_range("least_squares.gradient_tolerance", opt.gradient_tolerance, 0.0, kInf);
  require_range("least_squares.parameter_tolerance", opt.parameter_tolerance, 0.0, kInf);
  const Impl& m = *impl_;
  LeastSquaresResult r;
  for (size_t b = 0; b < m.blocks.size(); ++b) {
    const ParameterBlock& p = m.blocks[b];
    for (int i = 0; i < p.size; ++i)
      if (!std::isfinite(p.values[i]))
        throw InputError("LeastSquaresProblem::solve: parameter block " + std::to_string(b) + " value " + std::to_string(i) + " = " +
                         std::to_string(p.values[i]) + " is not finite");
    for (const auto& [i, lu] : p.bounds)
      if (!(p.values[i] >= lu.first && p.values[i] <= lu.second))
        throw InputError("LeastSquaresProblem::solve: parameter block " + std::to_string(b) + " value " + std::to_string(i) + " = " +
                         std::to_string(p.values[i]) + " is outside its bounds [" + std::to_string(lu.first) + ", " +
                         std::to_string(lu.second) + "]");
    if (!p.constant) r.parameters += p.size;
  }
  for (const ResidualBlock& rb : m.residuals) r.residuals += rb.residuals;
  if (m.residuals.empty()) {
    r.converged = true;
    r.message = "no residual blocks";
    return r;
  }
  quiet_glog();

  CallbackState state;
  Callback callback(opt.callback, state);
  ceres::Problem problem;
  for (const ParameterBlock& p : m.blocks) problem.AddParameterBlock(p.values, p.size);
  std::vector<double*> params;
  for (const ResidualBlock& rb : m.residuals) {
    params.clear();
    for (int b : rb.blocks) params.push_back(m.blocks[b].values);
    ceres::CostFunction* cost = nullptr;
    if (rb.derivatives == Derivatives::analytic) {
      cost = new AnalyticCost(rb, m.blocks, state);
    } else {
      auto* numeric = new ceres::DynamicNumericDiffCostFunction<ResidualOnly, ceres::CENTRAL>(new ResidualOnly{&rb.fn, &state});
      for (int b : rb.blocks) numeric->AddParameterBlock(m.blocks[b].size);
      numeric->SetNumResiduals(rb.residuals);
      cost = numeric;
    }
    problem.AddResidualBlock(cost, make_loss(rb.loss), params);
  }
  for (const ParameterBlock& p : m.blocks) {
    if (p.constant) problem.SetParameterBlockConstant(p.values);
    for (const auto& [i, lu] : p.bounds) {
      if (lu.first > -kInf) problem.SetParameterLowerBound(p.values, i, lu.first);
      if (lu.second < kInf) problem.SetParameterUpperBound(p.values, i, lu.second);
    }
  }

  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  const bool dense = opt.linear_solver == LinearSolver::dense_qr ||
                     (opt.linear_solver == LinearSolver::automatic && r.parameters <= 200);
  o.linear_solver_type = dense ? ceres::DENSE_QR : ceres::SPARSE_NORMAL_CHOLESKY;
  set_stops(o, opt, &callback);
  o.num_threads = opt.threads;
  std::string invalid;
  if (!o.IsValid(&invalid)) throw InputError("LeastSquaresProblem::solve: " + invalid);

  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  if (state.error) std::rethrow_exception(state.error);
  r.initial_cost = summary.initial_cost;
  r.final_cost = summary.final_cost;
  r.iterations = std::max(0, summary.num_successful_steps) + std::max(0, summary.num_unsuccessful_steps);
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  r.message = state.stopped ? "stopped by the callback" : summary.message;
  return r;
}

}  // namespace anthesis::core
