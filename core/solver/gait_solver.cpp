#include "core/solver/gait_solver.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/workspace.hpp"
#include "core/solver/adjoint_gradient.hpp"
#include "core/solver/gait_objective.hpp"

namespace gaitopt {
namespace {

using Clock = std::chrono::steady_clock;

// The GaitObjective, adding up where the time goes and raising `stop` (the minimiser's cancel
// flag) at the deadline or on the user's cancel, so that both act between two evaluations
// rather than only between two iterations.
class TimedObjective : public Objective {
 public:
  TimedObjective(GaitObjective& objective, AdjointGradient& adjoint, GaitSolverSummary& summary,
                 const std::atomic<bool>* user_cancel, std::function<bool()> past_deadline)
      : objective_(objective),
        adjoint_(adjoint),
        summary_(summary),
        user_cancel_(user_cancel),
        past_deadline_(std::move(past_deadline)) {}
  bool evaluate(const Eigen::VectorXd& y, double* f, Eigen::VectorXd* gradient) override {
    if (user_cancel_ != nullptr && user_cancel_->load()) {
      cancelled_ = true;
      stop_ = true;
    }
    if (past_deadline_()) {
      deadline_ = true;
      stop_ = true;
    }
    if (stop_) return false;
    const bool ok = objective_.evaluate(y, f, gradient);
    summary_.forward_seconds += adjoint_.stats().forward_seconds;
    if (gradient != nullptr) summary_.adjoint_seconds += adjoint_.stats().backward_seconds;
    if (objective_.lastStatus().cancelled) {
      cancelled_ = true;
      stop_ = true;
    }
    return ok;
  }
  bool cancelled() const { return cancelled_; }
  bool pastDeadline() const { return deadline_; }
  const std::atomic<bool>* stopFlag() const { return &stop_; }

 private:
  GaitObjective& objective_;
  AdjointGradient& adjoint_;
  GaitSolverSummary& summary_;
  const std::atomic<bool>* user_cancel_;
  std::function<bool()> past_deadline_;
  std::atomic<bool> stop_{false};
  bool cancelled_ = false;
  bool deadline_ = false;
};

double defaultControlScale(const GaitProblem& p) {
  const Model& model = *p.model;
  Workspace ws(model);
  forwardKinematics(model, ws, Eigen::VectorXd::Zero(model.nq));
  const double leg = std::abs(contactPosition(model, ws.tree, p.stance).z());
  double mass = 0.0;
  for (const Body& body : model.bodies) mass += body.inertia_B.m;
  return 0.25 * mass * model.gravity_W.norm() * leg;
}

std::string fieldError(const char* field, const char* problem) {
  return std::string(field) + ": " + problem;
}

}  // namespace

const char* toString(SolverTermination termination) {
  switch (termination) {
    case SolverTermination::kConverged:
      return "converged";
    case SolverTermination::kIterationLimit:
      return "iteration_limit";
    case SolverTermination::kTimeLimit:
      return "time_limit";
    case SolverTermination::kCancelled:
      return "cancelled";
    case SolverTermination::kDiverged:
      return "diverged";
    case SolverTermination::kStalled:
      return "stalled";
  }
  return "unknown";
}

std::string GaitSolverOptions::validate() const {
  if (nodes < 2 || nodes > kMaxNodes) return fieldError("nodes", "must be in [2, 400]");
  if (!(control_scale_Nm >= 0.0) || !std::isfinite(control_scale_Nm))
    return fieldError("control_scale_Nm", "must be finite and >= 0 (0: automatic)");
  if (!(torque_weight >= 0.0) || !std::isfinite(torque_weight))
    return fieldError("torque_weight", "must be finite and >= 0");
  if (!(continuity_tolerance > 0.0)) return fieldError("continuity_tolerance", "must be > 0");
  if (!(penalty_weight > 0.0) || !std::isfinite(penalty_weight))
    return fieldError("penalty_weight", "must be finite and > 0");
  if (!(penalty_growth > 1.0)) return fieldError("penalty_growth", "must be > 1");
  if (!(max_penalty_weight >= penalty_weight))
    return fieldError("max_penalty_weight", "must be >= penalty_weight");
  if (max_outer_iterations < 1) return fieldError("max_outer_iterations", "must be >= 1");
  if (max_iterations < 1) return fieldError("max_iterations", "must be >= 1");
  if (max_inner_iterations < 1) return fieldError("max_inner_iterations", "must be >= 1");
  if (!(gradient_tolerance >= 0.0)) return fieldError("gradient_tolerance", "must be >= 0");
  if (!(function_tolerance >= 0.0)) return fieldError("function_tolerance", "must be >= 0");
  if (!(max_time_seconds > 0.0)) return fieldError("max_time_seconds", "must be > 0");
  if (!(integration_tolerance > 0.0 && integration_tolerance < 1e-3))
    return fieldError("integration_tolerance", "must be in (0, 1e-3)");
  if (cost.type == CostType::kPositiveWork && !(cost.smoothing_W > 0.0))
    return fieldError("cost.smoothing_W", "must be > 0");
  if (restoration.max_iterations < 0)
    return fieldError("restoration.max_iterations", "must be >= 0");
  return {};
}

std::string GaitSolverSummary::briefReport() const {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer),
                "%s after %d iterations (%d rounds): E = %.4f J, |c| = %.3e, alpha = %.4f, "
                "%.2f s",
                toString(termination), iterations, outer_iterations, final_energy, final_residual,
                support_ratio, total_seconds);
  return buffer;
}

std::string GaitSolverSummary::fullReport() const {
  std::ostringstream out;
  char line[160];
  out << "Solver summary (gaitopt)\n";
  std::snprintf(line, sizeof(line), "  minimizer               %s, M = %d control nodes\n",
                minimizer == MinimizerType::kLbfgs ? "L-BFGS" : "conjugate gradient (PR+)", nodes);
  out << line;
  std::snprintf(line, sizeof(line), "  termination             %s: %s\n", toString(termination),
                message.c_str());
  out << line;
  std::snprintf(line, sizeof(line),
                "  iterations              %d in %d augmented-Lagrangian rounds\n", iterations,
                outer_iterations);
  out << line;
  std::snprintf(line, sizeof(line),
                "  evaluations             %d objective, %d gradient, %d take-off Jacobian\n",
                function_evaluations, gradient_evaluations, jacobian_evaluations);
  out << line;
  std::snprintf(line, sizeof(line), "  energy E                %.6f J (net actuator work, eq. 9)\n",
                final_energy);
  out << line;
  std::snprintf(line, sizeof(line), "  support ratio alpha     %.6f\n", support_ratio);
  out << line;
  std::snprintf(line, sizeof(line), "  continuity |c|          %.3e (initial %.3e)\n",
                final_residual, initial_residual);
  out << line;
  std::snprintf(line, sizeof(line), "  objective J             %.6f J, |grad| %.3e, W = %.3g\n",
                final_objective, final_gradient_norm, final_penalty_weight);
  out << line;
  std::snprintf(line, sizeof(line),
                "  time                    %.3f s: forward %.3f, adjoint %.3f, line search %.3f, "
                "restoration %.3f\n",
                total_seconds, forward_seconds, adjoint_seconds, line_search_seconds,
                restoration_seconds);
  out << line;
  if (!residual_history.empty()) {
    out << "  |c| per round          ";
    for (double r : residual_history) {
      std::snprintf(line, sizeof(line), " %.2e", r);
      out << line;
    }
    out << "\n";
  }
  return out.str();
}

GaitSolverSummary solveGait(const GaitProblem& problem, const GaitSolverOptions& options,
                            GaitSolution& solution) {
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  if (const std::string error = options.validate(); !error.empty())
    throw ProblemError(error.substr(0, error.find(':')), error);
  if (solution.z0p.size() != problem.nz0())
    throw ProblemError("initial_guess", "z0' must have " + std::to_string(problem.nz0()) +
                                            " entries (support posture, pre-landing velocity, "
                                            "support ratio)");
  if (solution.V.cols() != problem.nv() || solution.V.rows() < 2)
    throw ProblemError("initial_guess", "the controls must have " + std::to_string(problem.nv()) +
                                            " columns (support then flight torques) and >= 2 rows");
  const double alpha0 = solution.z0p(problem.nz0() - 1);
  if (!(alpha0 > 0.0 && alpha0 < 1.0))
    throw ProblemError("initial_guess", "the support ratio must lie strictly inside (0, 1)");
  if (solution.V.rows() != options.nodes) solution.V = resampleControls(solution.V, options.nodes);

  GaitSolverSummary summary;
  summary.minimizer = options.minimizer;
  summary.nodes = options.nodes;
  AdjointOptions adjoint_options;
  adjoint_options.cost = options.cost;
  adjoint_options.torque_weight = options.torque_weight;
  adjoint_options.penalty_weight = options.penalty_weight;
  adjoint_options.rtol = adjoint_options.atol = options.integration_tolerance;
  adjoint_options.rtol_adjoint = adjoint_options.atol_adjoint = options.integration_tolerance;
  adjoint_options.cancel = options.cancel;
  AdjointGradient adjoint(problem, options.nodes, adjoint_options);
  GaitObjective objective(adjoint, options.control_scale_Nm > 0.0 ? options.control_scale_Nm
                                                                  : defaultControlScale(problem));
  TimedObjective timed(objective, adjoint, summary, options.cancel,
                       [&] { return elapsed() > options.max_time_seconds; });
  Eigen::VectorXd y = objective.pack(solution.z0p, solution.V);
  const Eigen::VectorXd metric = objective.metric();

  auto finish = [&](SolverTermination termination, std::string message) {
    summary.termination = termination;
    summary.message = std::move(message);
    objective.unpack(y, solution.z0p, solution.V);
    ObjectiveValue value;
    adjoint.setTakeoffMultipliers(Eigen::VectorXd::Zero(2 * problem.nq));
    if (termination != SolverTermination::kCancelled &&
        adjoint.evaluate(solution.z0p, solution.V, value).ok) {
      summary.final_energy = value.net_work;
      summary.final_residual = value.residual_norm;
    }
    summary.support_ratio = solution.z0p(problem.nz0() - 1);
    summary.total_seconds = elapsed();
    return summary;
  };
  // ||c|| at y, -1 when y cannot be integrated.
  auto residualAt = [&] {
    Eigen::VectorXd z0p;
    Eigen::MatrixXd V;
    objective.unpack(y, z0p, V);
    ObjectiveValue value;
    return adjoint.evaluate(z0p, V, value).ok ? value.residual_norm : -1.0;
  };

  summary.initial_residual = residualAt();
  if (summary.initial_residual < 0.0)
    return finish(SolverTermination::kDiverged, "the initial guess cannot be integrated");

  auto restore = [&] {
    RestorationOptions restoration = options.restoration;
    restoration.tolerance = std::min(restoration.tolerance, 0.01 * options.continuity_tolerance);
    restoration.max_time_seconds = options.max_time_seconds - elapsed();
    RestorationSummary r = restoreContinuity(objective, y, restoration);
    summary.jacobian_evaluations += r.jacobian_evaluations;
    summary.function_evaluations += r.residual_evaluations;
    summary.restoration_seconds += r.seconds;
    return r;
  };
  Eigen::MatrixXd dc_dy;  // dc/dy at the restored start
  if (options.restore_continuity && options.restoration.max_iterations > 0) {
    RestorationSummary r = restore();
    if (r.cancelled) return finish(SolverTermination::kCancelled, "cancelled in restoration");
    if (elapsed() > options.max_time_seconds)
      return finish(SolverTermination::kTimeLimit, "time limit in restoration");
    dc_dy = std::move(r.jacobian);
  }

  Eigen::VectorXd multipliers = Eigen::VectorXd::Zero(2 * problem.nq);
  // Least-squares multipliers at the start: mu = -(J W^-1 J^T)^-1 J W^-1 grad(E + rho |v|^2),
  // the mu for which the start is stationary along the constraint normals. Without them the
  // first round trades continuity for (unphysical) negative net work.
  adjoint.setPenaltyWeight(0.0);
  double cost = 0.0;
  Eigen::VectorXd grad;
  if (dc_dy.size() != 0 && objective.evaluate(y, &cost, &grad)) {
    ++summary.function_evaluations;
    ++summary.gradient_evaluations;
    const Eigen::MatrixXd JWinv = dc_dy * metric.cwiseInverse().asDiagonal();
    multipliers = -(JWinv * dc_dy.transpose()).ldlt().solve(JWinv * grad);
    if (!multipliers.allFinite()) multipliers.setZero();
  }
  double weight = options.penalty_weight;
  double previous_residual = INFINITY;
  bool last_round_converged = false;
  for (int round = 0; round < options.max_outer_iterations; ++round) {
    adjoint.setPenaltyWeight(weight);
    adjoint.setTakeoffMultipliers(multipliers);
    MinimizerOptions inner;
    inner.type = options.minimizer;
    inner.max_iterations =
        std::min(options.max_inner_iterations, options.max_iterations - summary.iterations);
    inner.max_time_seconds = options.max_time_seconds - elapsed();
    inner.gradient_tolerance = options.gradient_tolerance;
    inner.function_tolerance = options.function_tolerance;
    inner.cancel = timed.stopFlag();
    const int round_start = summary.iterations;
    bool callback_stop = false;
    inner.callback = [&](const IterationSummary& it) {
      ++summary.iterations;
      summary.energy_history.push_back(objective.lastValue().net_work);
      summary.gradient_norm_history.push_back(it.gradient_norm);
      if (!options.callback) return true;
      SolverProgress progress;
      progress.iteration = round_start + it.iteration;
      progress.outer_iteration = round;
      progress.objective = it.cost;
      progress.gradient_norm = it.gradient_norm;
      progress.penalty_weight = weight;
      progress.elapsed_seconds = elapsed();
      callback_stop = !options.callback(progress);
      return !callback_stop;
    };
    const MinimizerSummary s = minimize(timed, metric, y, inner);
    ++summary.outer_iterations;
    summary.line_search_seconds += s.line_search_time_seconds;
    summary.function_evaluations += s.function_evaluations;
    summary.gradient_evaluations += s.gradient_evaluations;
    summary.final_objective = s.final_cost;
    summary.final_gradient_norm = s.final_gradient_norm;
    summary.final_penalty_weight = weight;
    if (timed.pastDeadline()) return finish(SolverTermination::kTimeLimit, "time limit");
    if (s.reason == TerminationReason::kCancelled || timed.cancelled() || callback_stop)
      return finish(SolverTermination::kCancelled, "cancelled");
    if (s.reason == TerminationReason::kNonFinite)
      return finish(SolverTermination::kDiverged, "non-finite objective: " + s.message);
    if (s.reason == TerminationReason::kTimeLimit || elapsed() > options.max_time_seconds)
      return finish(SolverTermination::kTimeLimit, "time limit");

    const double residual = residualAt();
    if (residual < 0.0)
      return finish(SolverTermination::kDiverged, "the iterate cannot be integrated");
    summary.residual_history.push_back(residual);
    last_round_converged = s.reason == TerminationReason::kConverged;
    if (residual <= options.continuity_tolerance && last_round_converged)
      return finish(SolverTermination::kConverged,
                    "continuity within tolerance, minimiser converged");
    if (summary.iterations >= options.max_iterations) break;
    // First-order multiplier update of the augmented Lagrangian; W grows only when the
    // residual stalls.
    multipliers += 2.0 * weight * adjoint.lastTakeoffResidual();
    if (residual > 0.25 * previous_residual)
      weight = std::min(options.max_penalty_weight, weight * options.penalty_growth);
    if (s.reason == TerminationReason::kLineSearchFailed && residual >= previous_residual &&
        weight >= options.max_penalty_weight) {
      char message[80];
      std::snprintf(message, sizeof(message), "line search failed with |c| = %.3e", residual);
      return finish(SolverTermination::kStalled, message);
    }
    previous_residual = residual;
  }
  // A small remaining gap: the restoration removes it without changing E noticeably.
  if (options.restore_continuity && last_round_converged) {
    const RestorationSummary r = restore();
    if (r.cancelled) return finish(SolverTermination::kCancelled, "cancelled in restoration");
    if (r.converged && r.final_residual <= options.continuity_tolerance)
      return finish(SolverTermination::kConverged, "continuity restored after the last round");
  }
  return finish(SolverTermination::kIterationLimit, "iteration limit");
}

}  // namespace gaitopt
