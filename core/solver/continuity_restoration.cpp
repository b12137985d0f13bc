#include "core/solver/continuity_restoration.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "core/solver/stopwatch.hpp"

namespace gaitopt {

RestorationSummary restoreContinuity(GaitObjective& objective, Eigen::VectorXd& y,
                                     const RestorationOptions& options) {
  const Stopwatch watch;
  auto elapsed = [&] { return watch.seconds(); };
  AdjointGradient& adjoint = objective.adjoint();
  const GaitProblem& p = adjoint.problem();
  const int nc = 2 * p.nq;
  const Eigen::VectorXd w_inv = objective.metric().cwiseInverse();
  RestorationSummary summary;
  Eigen::VectorXd trial_z0p;
  Eigen::MatrixXd trial_V, J;
  double damping = options.initial_damping;
  Eigen::VectorXd rows = Eigen::VectorXd::Ones(nc);
  rows.tail(p.nq).setConstant(options.velocity_row_scale_s > 0.0 ? options.velocity_row_scale_s
                                                                 : 0.2 * p.period);
  const double far_tolerance = options.far_jacobian_tolerance > adjoint.options().jacobian_tolerance
                                   ? options.far_jacobian_tolerance
                                   : 0.0;
  double previous_norm = INFINITY;  // ||c|| at the last Jacobian's point
  bool exact_from_now = false;      // a stop is due: its Jacobian at the adjoint's tolerance
  for (;;) {
    const bool far =
        far_tolerance > 0.0 && !exact_from_now && !(previous_norm <= options.far_residual);
    const AdjointStatus status =
        objective.takeoffJacobian(y, summary.jacobian, far ? far_tolerance : 0.0);
    ++summary.jacobian_evaluations;
    if (!status.ok) {
      summary.jacobian.resize(0, 0);
      summary.stop = status.cancelled ? RestorationStop::kCancelled : RestorationStop::kFailed;
      summary.message = "take-off Jacobian failed: " + status.message;
      break;
    }
    const double true_norm = adjoint.lastTakeoffResidual().norm();
    const Eigen::VectorXd c = rows.cwiseProduct(adjoint.lastTakeoffResidual());
    const double norm = c.norm();
    if (summary.iterations == 0) summary.initial_residual = true_norm;
    summary.final_residual = true_norm;
    previous_norm = true_norm;
    // A stop at a point whose Jacobian is coarse: the Jacobian there again, then the stop.
    auto stopHere = [&](RestorationStop stop, const char* message) {
      if (far) {
        exact_from_now = true;
        return false;
      }
      summary.stop = stop;
      summary.message = message;
      return true;
    };
    if (true_norm <= options.tolerance) {
      if (stopHere(RestorationStop::kConverged, "continuity residual below tolerance")) break;
      continue;
    }
    if (summary.iterations >= options.max_iterations) {
      if (stopHere(RestorationStop::kIterationLimit, "iteration limit")) break;
      continue;
    }
    if (elapsed() > options.max_time_seconds) {
      if (stopHere(RestorationStop::kTimeLimit, "time limit")) break;
      continue;
    }
    J.noalias() = rows.asDiagonal() * summary.jacobian;
    const Eigen::MatrixXd JWinv = J * w_inv.asDiagonal();
    const Eigen::MatrixXd S = JWinv * J.transpose();
    bool accepted = false;
    for (int attempt = 0; attempt < 16 && !accepted && elapsed() <= options.max_time_seconds;
         ++attempt) {
      // The metric-minimum-norm LM step: d = -W^-1 J^T (J W^-1 J^T + mu I)^-1 c.
      const Eigen::VectorXd m = (S + damping * Eigen::MatrixXd::Identity(nc, nc)).ldlt().solve(c);
      const Eigen::VectorXd d = -JWinv.transpose() * m;
      const double predicted = (c + J * d).norm();
      const Eigen::VectorXd trial = y + d;
      objective.unpack(trial, trial_z0p, trial_V);
      ObjectiveValue trial_value;
      const AdjointStatus trial_status = adjoint.evaluate(trial_z0p, trial_V, trial_value);
      ++summary.residual_evaluations;
      if (trial_status.cancelled) {
        summary.stop = RestorationStop::kCancelled;
        summary.message = "cancelled";
        summary.seconds = elapsed();
        return summary;
      }
      const double actual =
          trial_status.ok ? rows.cwiseProduct(adjoint.lastTakeoffResidual()).norm() : INFINITY;
      const double gain =
          (norm * norm - actual * actual) / std::max(1e-300, norm * norm - predicted * predicted);
      if (trial_status.ok && gain > 0.1) {
        y = trial;
        accepted = true;
        damping *= gain > 0.5 ? 0.2 : (gain < 0.25 ? 2.0 : 1.0);
      } else {
        damping *= 4.0;
      }
    }
    ++summary.iterations;
    if (!accepted) {
      const bool late = elapsed() > options.max_time_seconds;
      summary.stop = late ? RestorationStop::kTimeLimit : RestorationStop::kNoProgress;
      summary.message = late ? "time limit" : "no step reduced the residual";
      break;
    }
  }
  summary.seconds = elapsed();
  return summary;
}

}  // namespace gaitopt
