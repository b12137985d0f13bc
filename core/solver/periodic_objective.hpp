// The gait objective restricted to periodic steps, c(y) = 0 (eq. 20 as an equation): the
// minimisers of core/solver/minimizer run on it unchanged, and every point they accept is a
// periodic gait. This is the gradient-restoration scheme of Miele's sequential
// gradient-restoration algorithm, with the reference's CG or L-BFGS for the gradient phase:
//
//   - at a linearisation point y_k (periodic) the exact take-off Jacobian J = dc/dy
//     (AdjointGradient::takeoffJacobian) gives the metric projection onto the tangent space
//     P = I - w^-1 J^T (J w^-1 J^T)^-1 J;
//   - a trial point x is first restored: x <- x - w^-1 B^T (B w^-1 B^T)^-1 c(x), repeated until
//     ||c|| <= tolerance (forward solves only; B starts at J and takes Broyden's update after
//     each correction); f is the objective there and the gradient the projected one,
//     P_z^T df/dy with the projection P_z of the restored point z itself (its Jacobian comes
//     from the gradient's backward solve), which is the gradient of the Lagrangian
//     df/dy + J_z^T mu with the least-squares multipliers mu;
//   - an accepted point is replaced by its restored point (retract), which becomes the next
//     linearisation point, with the Jacobian already computed there.
//
// The penalty of eq. 20 with a fixed W leaves an O(1/W) gap, and an augmented Lagrangian on
// this problem stalled at |c| ~ 1e-3 (docs/solver.md): here the residual stays below the
// tolerance at every accepted iterate, so convergence is the minimiser's own test on the
// projected gradient.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

#include "core/solver/gait_objective.hpp"

namespace gaitopt {

struct PeriodicObjectiveOptions {
  double tolerance = 1e-8;   // on ||c|| after restoring a trial point (rad, m, rad/s, m/s)
  int max_corrections = 12;  // restoration steps per trial point
  // A correction must shrink ||c|| by at least this factor; if it does not, it is undone and
  // the exact Jacobian replaces Broyden's there, at most max_jacobian_refreshes times. Then
  // the trial point counts as undefined and the line search steps back.
  double min_contraction = 0.5;
  // A trial point whose residual exceeds this before any correction is too far off the
  // manifold for the corrections to bring back; it counts as undefined at the cost of one
  // forward solve.
  double max_initial_residual = 5.0;
  int max_jacobian_refreshes = 1;
  // When the corrections stop contracting above `tolerance`, the best point seen counts as
  // restored if its ||c|| is at most this: the floor of the forward solve's own error, where c
  // changes by its global error with any change of the step sequence, can lie above
  // `tolerance` at a loose integration tolerance. 0: never.
  double acceptable_residual = 0.0;
  // While ||c|| exceeds coarse_residual, the corrections' forward solves run at rtol = atol =
  // coarse_tolerance instead of the objective's own, when that is larger (0: never). Their
  // residual is exact to about that tolerance's global error, far below coarse_residual, and
  // only a point restored at full accuracy is ever accepted.
  double coarse_tolerance = 0.0;
  double coarse_residual = 1e-4;
  // The exact Jacobian a stalled correction falls back on has its costates solved at rtol
  // coarse_jacobian_tolerance (0: the adjoint's own) when ||c|| there exceeds coarse_residual:
  // it only serves the corrections, which Broyden's update then improves.
  double coarse_jacobian_tolerance = 0.0;
};

// Where the time goes, accumulated over the objective's life.
struct PeriodicObjectiveStats {
  int evaluations = 0;            // trial points
  int gradient_evaluations = 0;   // costate solves for the gradient (and its point's Jacobian)
  int residual_evaluations = 0;   // forward solves for the restoration
  int jacobian_evaluations = 0;   // take-off Jacobians apart from the gradients'
  int failed_restorations = 0;    // trial points that could not be restored
  double forward_seconds = 0.0;   // all state integrations, Jacobians' included
  double adjoint_seconds = 0.0;   // costate integrations of the gradients
  double jacobian_seconds = 0.0;  // the separate Jacobians, their forward solves included
};

class PeriodicObjective : public Objective {
 public:
  PeriodicObjective(GaitObjective& objective, const PeriodicObjectiveOptions& options);

  // Makes y (which should be periodic) the linearisation point. `jacobian`: dc/dy at y when
  // already known (from the restoration), else computed.
  AdjointStatus linearise(const Eigen::VectorXd& y, const Eigen::MatrixXd* jacobian = nullptr);

  bool evaluate(const Eigen::VectorXd& x, double* f, Eigen::VectorXd* gradient) override;
  bool retract(Eigen::VectorXd& x, double* f, Eigen::VectorXd* gradient) override;
  // dx <- P dx at the linearisation point.
  void tangent(Eigen::VectorXd& dx) override;

  // The objective's pieces and ||c|| at the last retracted (accepted) point.
  const ObjectiveValue& acceptedValue() const { return accepted_value_; }
  double acceptedResidual() const { return accepted_residual_; }
  const AdjointStatus& lastStatus() const { return status_; }
  const PeriodicObjectiveStats& stats() const { return stats_; }

 private:
  bool restore(Eigen::VectorXd& z, double* f);
  void project(const Eigen::VectorXd& raw_gradient, Eigen::VectorXd& gradient);
  // The last trial point's raw gradient projected with its own Jacobian.
  void projectAtTrialPoint(Eigen::VectorXd& gradient);

  GaitObjective& objective_;
  PeriodicObjectiveOptions options_;
  Eigen::VectorXd w_, w_inv_;
  Eigen::MatrixXd J_, JWinv_;            // dc/dy at the linearisation point and J w^-1
  Eigen::LDLT<Eigen::MatrixXd> normal_;  // J w^-1 J^T
  Eigen::MatrixXd B_, BWinv_;            // the restoration's Broyden Jacobian, B w^-1
  Eigen::LDLT<Eigen::MatrixXd> normalB_;
  Eigen::VectorXd c_prev_, best_z_;
  // ||c|| of the last trial point before its corrections: when below coarse_residual, the next
  // trial point starts at full accuracy (a coarse solve there would be one solve too many).
  double last_initial_residual_ = INFINITY;
  bool linearised_ = false;
  Eigen::VectorXd last_x_, last_z_, last_raw_gradient_, multipliers_, step_;
  Eigen::MatrixXd last_J_, trial_JWinv_;  // dc/dy at the last restored trial point, J w^-1
  Eigen::LDLT<Eigen::MatrixXd> trial_normal_;
  double last_f_ = 0.0, last_residual_ = 0.0;
  // The last point evaluated with its gradient (the line search's last good point).
  Eigen::VectorXd kept_x_, kept_z_, kept_raw_gradient_;
  Eigen::MatrixXd kept_J_;
  double kept_f_ = 0.0, kept_residual_ = 0.0;
  ObjectiveValue last_value_, kept_value_, accepted_value_;
  double accepted_residual_ = 0.0;
  bool last_has_gradient_ = false;
  AdjointStatus status_;
  PeriodicObjectiveStats stats_;
};

}  // namespace gaitopt
