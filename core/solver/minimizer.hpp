// Unconstrained minimisation in a Hilbert space with a diagonal metric: the reference's
// conjugate gradient (nonlinear CG, Polak-Ribiere+ with restarts) and L-BFGS, both with a line
// search meeting the strong Wolfe conditions. Options in, summary out, as in Ceres.
//
// The metric makes the iteration independent of the discretisation: with piecewise-linear
// controls on M nodes the L2 inner product <a, b> = sum_i w_i a_i b_i (lumped mass weights),
// and the gradient in it is w^-1 times the partial derivatives.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace gaitopt {

// The function to minimise. evaluate() returns false when f is not defined at x (a failed
// integration, a singular configuration): the line search then steps back.
class Objective {
 public:
  virtual ~Objective() = default;
  // f(x), and its partial derivatives df/dx_i into *gradient when non-null.
  virtual bool evaluate(const Eigen::VectorXd& x, double* f, Eigen::VectorXd* gradient) = 0;
  // Called with each accepted point of a line search, its f and gradient: may move x (a
  // retraction onto a constraint manifold) and update both. False: x cannot be moved there.
  virtual bool retract(Eigen::VectorXd& /*x*/, double* /*f*/, Eigen::VectorXd* /*gradient*/) {
    return true;
  }
  // Maps a search direction dx at the current point onto the directions the constraints
  // allow (their tangent space; orthogonal in the metric). The identity by default.
  virtual void tangent(Eigen::VectorXd& /*dx*/) {}
};

enum class MinimizerType { kConjugateGradient, kLbfgs };

enum class TerminationReason {
  kConverged,         // a convergence test held
  kIterationLimit,    // max_iterations reached
  kTimeLimit,         // max_time_seconds reached
  kCancelled,         // the cancel flag was raised
  kNonFinite,         // f or its gradient not finite at the start
  kLineSearchFailed,  // no step satisfied the Wolfe conditions along a descent direction
};
const char* toString(TerminationReason reason);

struct IterationSummary {
  int iteration = 0;
  double cost = 0.0;
  double gradient_norm = 0.0;  // in the metric
  double step_size = 0.0;      // along the search direction
  int line_search_evaluations = 0;
  bool restarted = false;  // CG: steepest descent this iteration
};

struct MinimizerOptions {
  MinimizerType type = MinimizerType::kLbfgs;
  int max_iterations = 500;
  double max_time_seconds = 1e9;
  // Converged when the metric norm of the gradient falls below gradient_tolerance times its
  // initial value, or when an iteration changes f by less than function_tolerance * max(1, |f|).
  double gradient_tolerance = 1e-8;
  double function_tolerance = 1e-12;
  // > 0: the gradient test is relative to this metric norm instead of the initial gradient's,
  // and is tried at the start too (a start at an optimum then stops at once).
  double gradient_reference = 0.0;
  int lbfgs_memory = 10;
  int cg_restart_interval = 0;  // 0: restart every dimension-many iterations
  double wolfe_c1 = 1e-4;       // sufficient decrease
  double wolfe_c2 = 0.9;  // curvature; CG needs a tighter value (0.1 is used for it if left at 0.9)
  int max_line_search_evaluations = 40;
  double initial_step = 1.0;                  // first trial step of the first iteration
  const std::atomic<bool>* cancel = nullptr;  // checked between evaluations
  // Called after every iteration; returning false stops with kCancelled.
  std::function<bool(const IterationSummary&)> callback;

  // Empty when valid, else the broken rule naming the option.
  std::string validate() const;
};

struct MinimizerSummary {
  TerminationReason reason = TerminationReason::kConverged;
  std::string message;
  int iterations = 0;
  int function_evaluations = 0;
  int gradient_evaluations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double initial_gradient_norm = 0.0;  // in the metric
  double final_gradient_norm = 0.0;
  double total_time_seconds = 0.0;
  double line_search_time_seconds = 0.0;  // inside line searches (includes their evaluations)
  std::vector<IterationSummary> history;

  bool usable() const { return reason != TerminationReason::kNonFinite; }
  std::string briefReport() const;
  std::string fullReport() const;
};

// Minimises `objective` from x (updated in place) with the diagonal metric `metric` (all > 0;
// size of x).
MinimizerSummary minimize(Objective& objective, const Eigen::VectorXd& metric, Eigen::VectorXd& x,
                          const MinimizerOptions& options);

}  // namespace gaitopt
