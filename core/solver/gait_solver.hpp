// The minimum-energy running solver (section 3): the Bolza problem of the reference minimised
// by conjugate gradient or L-BFGS on the adjoint gradient, with take-off continuity (eq. 20)
// enforced by an augmented Lagrangian instead of a fixed penalty, so that the final residual
// can be driven below a tolerance rather than leaving an O(1/W) gap.
//
// One solve:
//   1. restoration (optional): Levenberg-Marquardt on c = 0 from the initial guess, then the
//      least-squares multipliers mu_0 at the restored start;
//   2. outer iterations k: minimise J_k = E + rho int |v|^2 + mu_k . c + W_k |c|^2 with the
//      chosen minimiser, then mu_{k+1} = mu_k + 2 W_k c and W grows when ||c|| did not fall
//      to a quarter of its previous value;
//   3. converged when ||c|| <= continuity_tolerance after an inner minimisation that stopped by
//      its own convergence test; after the last round the restoration may close a small gap.
// Options in, summary out, as in Ceres: GaitSolverOptions, GaitSolverSummary::fullReport().
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "core/problem/gait_problem.hpp"
#include "core/problem/running_cost.hpp"
#include "core/solver/continuity_restoration.hpp"
#include "core/solver/initial_guess.hpp"
#include "core/solver/minimizer.hpp"

namespace gaitopt {

enum class SolverTermination {
  kConverged,       // ||c|| <= continuity_tolerance and the last minimisation converged
  kIterationLimit,  // max_iterations or max_outer_iterations reached
  kTimeLimit,       // max_time_seconds reached
  kCancelled,       // the cancel flag was raised or the callback returned false
  kDiverged,        // non-finite values or dynamics that cannot be integrated at the start
  kStalled,         // no step reduced the objective any more while ||c|| > tolerance
};
const char* toString(SolverTermination termination);

// What the progress callback sees after every iteration of the minimiser.
struct SolverProgress {
  int iteration = 0;        // over all outer iterations
  int outer_iteration = 0;  // augmented-Lagrangian round
  double objective = 0.0;   // J_k [J]
  double gradient_norm = 0.0;
  double penalty_weight = 0.0;  // W_k
  double elapsed_seconds = 0.0;
};

struct GaitSolverOptions {
  int nodes = 10;  // M control nodes per phase, 2..kMaxNodes
  static constexpr int kMaxNodes = 400;
  MinimizerType minimizer = MinimizerType::kLbfgs;
  CostOptions cost;  // net work (eq. 9) by default
  // rho [J/(N m)^2 per unit tau]: torque-squared regularisation; it makes the singular net-work
  // problem well posed. The energy is always reported without it.
  double torque_weight = 1e-4;
  // Torque scale of the metric [N m] (GaitObjective); 0: a quarter of the robot's weight times
  // its leg length (the stance foot's depth below the base at zero joint angles).
  double control_scale_Nm = 0.0;
  double continuity_tolerance = 1e-6;  // on ||c|| (rad, m, rad/s, m/s)
  double penalty_weight = 1e3;         // W_0
  double penalty_growth = 10.0;
  double max_penalty_weight = 1e9;
  int max_outer_iterations = 20;
  int max_iterations = 2000;          // minimiser iterations over all rounds
  int max_inner_iterations = 300;     // per round
  double gradient_tolerance = 1e-6;   // relative, per round (see MinimizerOptions)
  double function_tolerance = 1e-12;  // relative, per round
  double max_time_seconds = 600.0;
  bool restore_continuity = true;  // step 1 and a final polish of the residual
  RestorationOptions restoration;
  double integration_tolerance = 1e-10;  // CVODES rtol = atol, forward and adjoint
  const std::atomic<bool>* cancel = nullptr;
  std::function<bool(const SolverProgress&)> callback;  // false stops with kCancelled

  // Empty when valid, else "field: problem".
  std::string validate() const;
};

struct GaitSolverSummary {
  SolverTermination termination = SolverTermination::kConverged;
  std::string message;
  MinimizerType minimizer = MinimizerType::kLbfgs;
  int nodes = 0;
  int iterations = 0;
  int outer_iterations = 0;
  int function_evaluations = 0;
  int gradient_evaluations = 0;
  int jacobian_evaluations = 0;  // restoration
  double initial_residual = 0.0;
  double final_residual = 0.0;
  double final_energy = 0.0;     // net actuator work of the step E [J] (eq. 9)
  double final_objective = 0.0;  // J of the last round [J]
  double final_gradient_norm = 0.0;
  double final_penalty_weight = 0.0;
  double support_ratio = 0.0;
  std::vector<double> energy_history;         // E after every iteration [J]
  std::vector<double> gradient_norm_history;  // metric norm after every iteration
  std::vector<double> residual_history;       // ||c|| after every round
  double forward_seconds = 0.0;               // state integrations, line searches included
  double adjoint_seconds = 0.0;               // costate integrations
  double line_search_seconds = 0.0;           // inside line searches, their integrations included
  double restoration_seconds = 0.0;
  double total_seconds = 0.0;

  bool converged() const { return termination == SolverTermination::kConverged; }
  std::string briefReport() const;
  std::string fullReport() const;
};

// Solves from `solution` (the initial guess or a previous result; its V is resampled to
// options.nodes when its node count differs) and leaves the last iterate in it. Throws
// ProblemError naming the option when options.validate() fails or the guess has the wrong size.
GaitSolverSummary solveGait(const GaitProblem& problem, const GaitSolverOptions& options,
                            GaitSolution& solution);

}  // namespace gaitopt
