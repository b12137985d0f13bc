// Restoration of take-off continuity (eq. 20 as an equation, c(z1) = 0): Levenberg-Marquardt on
// the residual c(y) of the minimiser's variables y, with the exact Jacobian from one costate
// solve per row of c (AdjointGradient::takeoffJacobian) and the step measured in the metric of
// the function space, so that torques (cheap in L2) carry most of each correction.
//
// Used to make the initial guess periodic before the minimiser starts on the periodic steps
// (core/solver/periodic_objective).
#pragma once

#include <Eigen/Core>
#include <string>

#include "core/solver/gait_objective.hpp"

namespace gaitopt {

struct RestorationOptions {
  int max_iterations = 100;
  double tolerance = 1e-8;        // stop when ||c|| falls below it (mixed units, eq. 20)
  double initial_damping = 1e-2;  // LM damping of the first step [units of ||J w^-1/2||^2]
  double max_time_seconds = 1e9;
  // The velocity rows of c enter the least-squares model multiplied by this time [s] (a
  // velocity error times a time is a position error); 0: T / 5.
  double velocity_row_scale_s = 0.0;
  // Far from continuity (||c|| above far_residual at the last Jacobian's point) the take-off
  // Jacobian's costates are solved at rtol far_jacobian_tolerance when that is looser than the
  // adjoint's own (0: never): a step there needs the Jacobian to a few digits. c itself is
  // always from a full-accuracy forward solve, and the restoration ends on a Jacobian at the
  // adjoint's own tolerance (the minimiser's first linearisation).
  double far_residual = 1e-3;
  double far_jacobian_tolerance = 1e-5;
};

// Why the restoration stopped.
enum class RestorationStop {
  kConverged,       // ||c|| <= tolerance
  kIterationLimit,  // max_iterations steps taken
  kTimeLimit,       // max_time_seconds reached
  kCancelled,       // the adjoint's cancel flag
  kFailed,          // the take-off Jacobian could not be computed
  kNoProgress,      // no damped step reduced the residual
};

struct RestorationSummary {
  RestorationStop stop = RestorationStop::kConverged;
  int iterations = 0;
  int jacobian_evaluations = 0;
  int residual_evaluations = 0;
  double initial_residual = 0.0;
  double final_residual = 0.0;
  bool converged() const { return stop == RestorationStop::kConverged; }
  std::string message;  // why it stopped, for people
  double seconds = 0.0;
  // dc/dy at the final y (from the last iteration's Jacobian); empty when that failed.
  Eigen::MatrixXd jacobian;
};

// Moves y (the GaitObjective's variables) toward ||c|| <= tolerance.
RestorationSummary restoreContinuity(GaitObjective& objective, Eigen::VectorXd& y,
                                     const RestorationOptions& options);

}  // namespace gaitopt
