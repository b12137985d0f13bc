// The minimum-energy running solver (section 3): the Bolza problem of the reference minimised
// by conjugate gradient or L-BFGS on the adjoint gradient, with take-off continuity (eq. 20)
// held as an equation rather than a fixed penalty, so that there is no O(1/W) gap.
//
// One solve:
//   1. restoration: Levenberg-Marquardt on c = 0 from the initial guess to a periodic step
//      (core/solver/continuity_restoration);
//   2. the chosen minimiser on the objective restricted to periodic steps
//      (core/solver/periodic_objective): every accepted iterate has ||c|| <= 0.1 times the
//      continuity tolerance and the gradient is the projected one (the Lagrangian's);
//   3. converged when the minimiser's own test holds: the projected gradient's metric norm
//      below gradient_tolerance of its initial value, or a relative change of the objective
//      below function_tolerance in one iteration.
// Options in, summary out, as in Ceres: GaitSolverOptions, GaitSolverSummary::fullReport().
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/problem/gait_problem.hpp"
#include "core/problem/physical_constraints.hpp"
#include "core/problem/running_cost.hpp"
#include "core/solver/continuity_restoration.hpp"
#include "core/solver/initial_guess.hpp"
#include "core/solver/minimizer.hpp"
#include "core/solver/phase_executor.hpp"
#include "core/solver/solver_progress.hpp"

namespace gaitopt {

enum class SolverTermination {
  kConverged,       // the minimiser's convergence test held at a periodic step
  kIterationLimit,  // max_iterations (or the restoration's) reached
  kTimeLimit,       // max_time_seconds reached
  kCancelled,       // the cancel flag was raised or the callback returned false
  kDiverged,        // non-finite values or dynamics that cannot be integrated at the start
  kStalled,         // no step reduced the objective, or the guess could not be made periodic
};
const char* toString(SolverTermination termination);

struct GaitSolverOptions {
  int nodes = 10;  // M control nodes per phase, 2..kMaxNodes
  static constexpr int kMaxNodes = 400;
  MinimizerType minimizer = MinimizerType::kLbfgs;
  CostOptions cost;  // net work (eq. 9) by default
  // rho [J/(N m)^2 per unit tau]: torque-squared regularisation of the hybrid dynamics'
  // torques; it makes the singular net-work problem well posed. The energy is always reported
  // without it.
  double torque_weight = 1e-4;
  // The support ratio alpha: empty to optimise it (the reference's z0'), or a value in (0, 1)
  // at which it is held (the duty factor a controller engineer may prescribe).
  std::optional<double> fixed_support_ratio;
  // Physical-validity conditions enforced as penalties (core/problem/physical_constraints).
  PhysicalConstraints physical;
  // The start is a warm start (a previous result, a neighbouring gait's solution): the gradient
  // test is then relative to the projected gradient at the restored default guess of the same
  // problem, the cold start's scale, instead of the start's own, and is tried at the start, so
  // that a start at an optimum stops at once. Costs one restoration of the default guess and
  // one gradient, counted in total_seconds.
  bool warm_start = false;
  // Joint-acceleration scale of the metric [rad/s^2] (GaitObjective); 0: 4 / T^2.
  double control_scale = 0.0;
  double continuity_tolerance = 1e-6;  // on ||c|| (rad, m, rad/s, m/s)
  int max_iterations = 1000;           // minimiser iterations
  double gradient_tolerance = 1e-2;    // relative to the initial projected gradient (warm_start)
  double function_tolerance = 1e-5;    // relative change of the objective in one iteration
  double max_time_seconds = 600.0;
  RestorationOptions restoration;  // its tolerance is capped at 0.1 continuity_tolerance
  int max_corrections = 12;        // restoration steps per trial point (PeriodicObjective)
  // CVODES rtol = atol of the state (forward). The five-link step amplifies the local error
  // about 1e4 times: at 1e-10 the take-off residual carries 1e-6 of noise, at 1e-12 below 1e-8
  // (docs/solver.md).
  double integration_tolerance = 1e-12;
  // The cost integrals' rtol = atol in the forward solves' error test, where looser than the
  // state's (AdjointOptions::integral_tolerance): the objective to about 1e-9 relative, four
  // orders below function_tolerance, in fewer steps where the physical penalty's integrand
  // bends (docs/solver.md).
  double cost_tolerance = 1e-9;
  // rtol = atol of the gradient's costate solves (with the take-off Jacobian's columns at a
  // trial point): the gradient to about 1e-7 relative against a solve at 1e-13, five orders
  // below what the minimiser's tests read, in 28-49 % fewer backward steps than at 1e-10
  // (docs/solver.md).
  double adjoint_tolerance = 1e-8;
  double jacobian_tolerance = 1e-8;  // the take-off Jacobian's costate solves (AdjointOptions)
  const std::atomic<bool>* cancel = nullptr;
  std::function<bool(const SolverProgress&)> callback;  // false stops with kCancelled
  // Runs each evaluation's support and flight phase, possibly at once on two threads
  // (AdjointOptions::phase_executor); null: in turn. The result does not depend on it.
  PhaseExecutor* phase_executor = nullptr;

  // Throws ProblemError naming the first option out of range, the physical constraints'
  // included (validatePhysicalConstraints); `model` is the robot they apply to.
  void validate(const Model& model) const;
};

struct GaitSolverSummary {
  SolverTermination termination = SolverTermination::kConverged;
  std::string message;
  MinimizerType minimizer = MinimizerType::kLbfgs;
  int nodes = 0;
  int iterations = 0;                  // minimiser iterations
  int restoration_iterations = 0;      // Levenberg-Marquardt steps of phase 1
  int function_evaluations = 0;        // trial points of the line searches
  int gradient_evaluations = 0;        // costate solves for the gradient and its Jacobian
  int residual_evaluations = 0;        // forward solves restoring trial points (and phase 1)
  int jacobian_evaluations = 0;        // separate take-off Jacobians (gradients carry theirs)
  double initial_residual = 0.0;       // ||c|| of the guess
  double final_residual = 0.0;         // ||c|| of the result
  double final_energy = 0.0;           // net actuator work of the step E [J] (eq. 9)
  double final_objective = 0.0;        // the minimised cost plus regularisation
  double initial_gradient_norm = 0.0;  // projected, metric norm, at the periodic start
  double final_gradient_norm = 0.0;
  double support_ratio = 0.0;
  bool support_ratio_held = false;            // GaitSolverOptions::fixed_support_ratio was set
  std::vector<double> energy_history;         // E after every iteration [J]
  std::vector<double> gradient_norm_history;  // projected gradient after every iteration
  std::vector<double> residual_history;       // ||c|| after every iteration
  double forward_seconds = 0.0;      // state integrations (restorations and Jacobians included)
  double adjoint_seconds = 0.0;      // costate integrations of the gradients (Jacobians too)
  double jacobian_seconds = 0.0;     // separate take-off Jacobians (forward solves included)
  double line_search_seconds = 0.0;  // inside line searches, their integrations included
  double restoration_seconds = 0.0;  // phase 1
  double total_seconds = 0.0;

  bool converged() const { return termination == SolverTermination::kConverged; }
  std::string briefReport() const;
  std::string fullReport() const;
};

// Solves from `solution` (the initial guess or a previous result; its V is resampled to
// options.nodes when its node count differs) and leaves the last iterate in it. Throws
// ProblemError naming the option when options.validate() fails, or kInitialGuess when the
// guess does not fit the problem (checkSolution).
GaitSolverSummary solveGait(const GaitProblem& problem, const GaitSolverOptions& options,
                            GaitSolution& solution);

}  // namespace gaitopt
