#include "core/solver/gait_solver.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/workspace.hpp"
#include "core/problem/control_nodes.hpp"
#include "core/solver/adjoint_gradient.hpp"
#include "core/solver/gait_objective.hpp"
#include "core/solver/periodic_objective.hpp"
#include "core/solver/stopwatch.hpp"

namespace gaitopt {
namespace {

// The PeriodicObjective raising `stop` (the minimiser's cancel flag) at the deadline or on the
// user's cancel, so that both act between two evaluations rather than only between two
// iterations.
class TimedObjective : public Objective {
 public:
  TimedObjective(PeriodicObjective& objective, const std::atomic<bool>* user_cancel,
                 std::function<bool()> past_deadline)
      : objective_(objective),
        user_cancel_(user_cancel),
        past_deadline_(std::move(past_deadline)) {}
  bool evaluate(const Eigen::VectorXd& y, double* f, Eigen::VectorXd* gradient) override {
    if (stopping()) return false;
    const bool ok = objective_.evaluate(y, f, gradient);
    noteCancel();
    return ok;
  }
  bool retract(Eigen::VectorXd& y, double* f, Eigen::VectorXd* gradient) override {
    if (stopping()) return false;
    const bool ok = objective_.retract(y, f, gradient);
    noteCancel();
    return ok;
  }
  void tangent(Eigen::VectorXd& dy) override { objective_.tangent(dy); }
  bool cancelled() const { return cancelled_; }
  bool pastDeadline() const { return deadline_; }
  const std::atomic<bool>* stopFlag() const { return &stop_; }

 private:
  bool stopping() {
    if (user_cancel_ != nullptr && user_cancel_->load()) cancelled_ = stop_ = true;
    if (past_deadline_()) deadline_ = stop_ = true;
    return stop_;
  }
  void noteCancel() {
    if (objective_.lastStatus().cancelled) cancelled_ = stop_ = true;
  }
  PeriodicObjective& objective_;
  const std::atomic<bool>* user_cancel_;
  std::function<bool()> past_deadline_;
  std::atomic<bool> stop_{false};
  bool cancelled_ = false;
  bool deadline_ = false;
};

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

void GaitSolverOptions::validate(const Model& model) const {
  using F = ProblemField;
  auto require = [](bool ok, ProblemField field, const char* problem) {
    if (!ok) throw ProblemError(field, problem);
  };
  // The upper bounds are the plausible ranges (api/openapi.yaml): values beyond them are typing
  // errors, not problems to hand a solver.
  require(nodes >= 2 && nodes <= kMaxNodes, F::kNodes, "must be in [2, 400]");
  require(control_scale >= 0.0 && control_scale <= 1e6, F::kControlScale,
          "must be in [0, 1e6] [rad/s^2] (0: 4 / T^2)");
  require(!fixed_support_ratio || (*fixed_support_ratio > 0.0 && *fixed_support_ratio < 1.0),
          F::kSupportRatio, "must lie strictly inside (0, 1)");
  require(torque_weight >= 0.0 && torque_weight <= 1e6, F::kTorqueWeight, "must be in [0, 1e6]");
  require(continuity_tolerance > 0.0 && continuity_tolerance <= 1.0, F::kContinuityTolerance,
          "must be in (0, 1]");
  require(max_iterations >= 1 && max_iterations <= 1000000, F::kMaxIterations,
          "must be in [1, 1000000]");
  require(max_corrections >= 1 && max_corrections <= 100, F::kMaxCorrections,
          "must be in [1, 100]");
  require(gradient_tolerance >= 0.0 && gradient_tolerance <= 1.0, F::kGradientTolerance,
          "must be in [0, 1]");
  require(function_tolerance >= 0.0 && function_tolerance <= 1.0, F::kFunctionTolerance,
          "must be in [0, 1]");
  require(max_time_seconds > 0.0 && max_time_seconds <= 1e6, F::kMaxTime,
          "must be in (0, 1e6] [s]");
  require(integration_tolerance > 0.0 && integration_tolerance < 1e-3, F::kIntegrationTolerance,
          "must be in (0, 1e-3)");
  require(cost_tolerance > 0.0 && cost_tolerance < 1e-3, F::kCostTolerance, "must be in (0, 1e-3)");
  require(adjoint_tolerance > 0.0 && adjoint_tolerance < 1e-3, F::kAdjointTolerance,
          "must be in (0, 1e-3)");
  require(jacobian_tolerance > 0.0 && jacobian_tolerance < 1e-3, F::kJacobianTolerance,
          "must be in (0, 1e-3)");
  require(
      cost.type != CostType::kPositiveWork || (cost.smoothing_W > 0.0 && cost.smoothing_W <= 1e6),
      F::kCostSmoothing, "must be in (0, 1e6] [W]");
  require(restoration.max_iterations >= 0 && restoration.max_iterations <= 10000,
          F::kRestorationMaxIterations, "must be in [0, 10000]");
  require(restoration.tolerance > 0.0 && restoration.tolerance <= 1.0, F::kRestorationTolerance,
          "must be in (0, 1]");
  require(restoration.initial_damping > 0.0 && restoration.initial_damping <= 1e6,
          F::kRestorationDamping, "must be in (0, 1e6]");
  require(restoration.max_time_seconds > 0.0 && restoration.max_time_seconds <= 1e9,
          F::kRestorationMaxTime, "must be in (0, 1e9] [s] (1e9: the solve's own limit only)");
  require(restoration.velocity_row_scale_s >= 0.0 && restoration.velocity_row_scale_s <= 100.0,
          F::kRestorationVelocityScale, "must be in [0, 100] [s] (0: T / 5)");
  validatePhysicalConstraints(physical, model);
}

std::string GaitSolverSummary::briefReport() const {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer),
                "%s after %d iterations: E = %.6f J, |c| = %.3e, |Pg| = %.3e, alpha = %.4f, "
                "%.2f s",
                toString(termination), iterations, final_energy, final_residual,
                final_gradient_norm, support_ratio, total_seconds);
  return buffer;
}

std::string GaitSolverSummary::fullReport() const {
  std::ostringstream out;
  char line[200];
  auto add = [&](const char* format, auto... args) {
    std::snprintf(line, sizeof(line), format, args...);
    out << line;
  };
  out << "Solver summary (gaitopt)\n";
  add("  minimizer               %s on periodic steps, M = %d control nodes\n",
      minimizer == MinimizerType::kLbfgs ? "L-BFGS" : "conjugate gradient (PR+)", nodes);
  out << "  termination             " << toString(termination) << ": " << message << "\n";
  add("  iterations              %d (restoration of the guess: %d)\n", iterations,
      restoration_iterations);
  add("  evaluations             %d trial points, %d gradients, %d restoring solves, "
      "%d take-off Jacobians\n",
      function_evaluations, gradient_evaluations, residual_evaluations, jacobian_evaluations);
  add("  energy E                %.6f J (net actuator work, eq. 9)\n", final_energy);
  add("  objective               %.6f (cost + torque regularisation)\n", final_objective);
  add("  support ratio alpha     %.6f%s\n", support_ratio, support_ratio_held ? " (held)" : "");
  add("  continuity |c|          %.3e (guess %.3e)\n", final_residual, initial_residual);
  add("  projected gradient      %.3e (start %.3e)\n", final_gradient_norm, initial_gradient_norm);
  add("  time                    %.3f s: forward %.3f, adjoint %.3f, take-off Jacobian %.3f, "
      "line search %.3f, restoration of the guess %.3f\n",
      total_seconds, forward_seconds, adjoint_seconds, jacobian_seconds, line_search_seconds,
      restoration_seconds);
  return out.str();
}

namespace {

// solveGait's phases, the minimiser's gradient test relative to `gradient_reference` when it
// is positive and its iterations capped at `max_iterations` (0: restore the start and find its
// projected gradient only).
GaitSolverSummary solveFrom(const GaitProblem& problem, const GaitSolverOptions& options,
                            GaitSolution& solution, double gradient_reference, int max_iterations) {
  const Stopwatch watch;
  auto elapsed = [&] { return watch.seconds(); };
  if (solution.V.rows() != options.nodes) solution.V = resampleControls(solution.V, options.nodes);
  const bool hold_support_ratio = options.fixed_support_ratio.has_value();
  if (hold_support_ratio) solution.z0p(problem.nz0() - 1) = *options.fixed_support_ratio;

  GaitSolverSummary summary;
  summary.minimizer = options.minimizer;
  summary.support_ratio_held = hold_support_ratio;
  summary.nodes = options.nodes;
  AdjointOptions adjoint_options;
  adjoint_options.cost = options.cost;
  adjoint_options.torque_weight = options.torque_weight;
  adjoint_options.physical = options.physical;
  adjoint_options.penalty_weight = 0.0;  // continuity is held by the restoration, not a penalty
  adjoint_options.rtol = adjoint_options.atol = options.integration_tolerance;
  adjoint_options.integral_tolerance = options.cost_tolerance;
  adjoint_options.rtol_adjoint = adjoint_options.atol_adjoint = options.adjoint_tolerance;
  adjoint_options.jacobian_tolerance = options.jacobian_tolerance;
  adjoint_options.cancel = options.cancel;
  adjoint_options.phase_executor = options.phase_executor;
  AdjointGradient adjoint(problem, options.nodes, adjoint_options);
  const double control_scale =
      options.control_scale > 0.0 ? options.control_scale : 4.0 / (problem.period * problem.period);
  GaitObjective objective(adjoint, control_scale, hold_support_ratio);
  PeriodicObjectiveOptions periodic_options;
  periodic_options.tolerance = 0.1 * options.continuity_tolerance;
  // A forward solve at 1e-9 takes about 60 % of the steps of one at 1e-12, and its c is exact
  // to about 3e-7, 300 times below the coarse stage's end at ||c|| = 1e-4 (docs/solver.md).
  constexpr double kCoarseTolerance = 1e-9;
  if (options.integration_tolerance < kCoarseTolerance)
    periodic_options.coarse_tolerance = kCoarseTolerance;
  // The Jacobian a stalled correction falls back on, far from the manifold, to the digits the
  // restoration's far steps use (docs/solver.md).
  if (options.jacobian_tolerance < options.restoration.far_jacobian_tolerance)
    periodic_options.coarse_jacobian_tolerance = options.restoration.far_jacobian_tolerance;
  periodic_options.acceptable_residual = options.continuity_tolerance;
  periodic_options.max_corrections = options.max_corrections;
  PeriodicObjective periodic(objective, periodic_options);
  TimedObjective timed(periodic, options.cancel,
                       [&] { return elapsed() > options.max_time_seconds; });
  Eigen::VectorXd y = objective.pack(solution.z0p, solution.V);

  auto finish = [&](SolverTermination termination, std::string message) {
    summary.termination = termination;
    summary.message = std::move(message);
    objective.unpack(y, solution.z0p, solution.V);
    ObjectiveValue value;
    if (termination == SolverTermination::kCancelled) {
      // The raised flag stops every integration: the last accepted iterate's values stand.
      if (!summary.energy_history.empty()) {
        summary.final_energy = periodic.acceptedValue().net_work;
        summary.final_objective = periodic.acceptedValue().objective;
        summary.final_residual = periodic.acceptedResidual();
      }
    } else if (adjoint.evaluate(solution.z0p, solution.V, value).ok) {
      summary.final_energy = value.net_work;
      summary.final_objective = value.objective;
      summary.final_residual = value.residual_norm;
    }
    const PeriodicObjectiveStats& st = periodic.stats();
    summary.function_evaluations += st.evaluations;
    summary.gradient_evaluations += st.gradient_evaluations;
    summary.residual_evaluations += st.residual_evaluations;
    summary.jacobian_evaluations += st.jacobian_evaluations;
    summary.forward_seconds += st.forward_seconds;
    summary.adjoint_seconds += st.adjoint_seconds;
    summary.jacobian_seconds += st.jacobian_seconds;
    summary.support_ratio = solution.z0p(problem.nz0() - 1);
    summary.total_seconds = elapsed();
    return summary;
  };

  {
    Eigen::VectorXd z0p;
    Eigen::MatrixXd V;
    objective.unpack(y, z0p, V);
    ObjectiveValue value;
    if (!adjoint.evaluate(z0p, V, value).ok || !std::isfinite(value.objective))
      return finish(SolverTermination::kDiverged, "the initial guess cannot be integrated");
    summary.initial_residual = value.residual_norm;
  }

  // Phase 1: a periodic start.
  RestorationOptions restoration = options.restoration;
  restoration.tolerance = std::min(restoration.tolerance, periodic_options.tolerance);
  restoration.max_time_seconds = options.max_time_seconds - elapsed();
  // Far from periodic the flight phase's end is far from the support phase's, and a support
  // arc started from it can reach configurations no step passes (a free base's Euler angles at
  // pi / 2): the guess is restored on one support arc from landing, as eq. 20 states c. Both
  // residuals vanish on the same periodic steps.
  AdjointOptions one_sided = adjoint_options;
  one_sided.two_sided_support = false;
  AdjointGradient restoring_adjoint(problem, options.nodes, one_sided);
  GaitObjective restoring(restoring_adjoint, control_scale, hold_support_ratio);
  const RestorationSummary r = restoreContinuity(restoring, y, restoration);
  summary.restoration_iterations = r.iterations;
  summary.jacobian_evaluations += r.jacobian_evaluations;
  summary.residual_evaluations += r.residual_evaluations;
  summary.restoration_seconds = r.seconds;
  if (r.stop == RestorationStop::kCancelled)
    return finish(SolverTermination::kCancelled, "cancelled in the restoration");
  if (elapsed() > options.max_time_seconds)
    return finish(SolverTermination::kTimeLimit, "time limit in the restoration");
  if (!(r.converged() || r.final_residual <= options.continuity_tolerance)) {
    char message[96];
    std::snprintf(message, sizeof(message),
                  "the initial guess could not be made periodic: |c| = %.3e after %d "
                  "restoration steps",
                  r.final_residual, r.iterations);
    // The restoration's reason in full: it may carry CVODES's own message.
    return finish(r.stop == RestorationStop::kIterationLimit ? SolverTermination::kIterationLimit
                                                             : SolverTermination::kStalled,
                  std::string(message) + " (" + r.message + ")");
  }
  // The minimiser's linearisation is of the two-sided residual: its own Jacobian.
  if (const AdjointStatus s = periodic.linearise(y); !s.ok)
    return finish(s.cancelled ? SolverTermination::kCancelled : SolverTermination::kDiverged,
                  "linearisation at the periodic start failed: " + s.message);

  // Phase 2: the minimiser on the periodic steps.
  MinimizerOptions inner;
  inner.type = options.minimizer;
  inner.max_iterations = max_iterations;
  inner.gradient_reference = gradient_reference;
  inner.max_time_seconds = options.max_time_seconds - elapsed();
  inner.gradient_tolerance = options.gradient_tolerance;
  inner.function_tolerance = options.function_tolerance;
  inner.initial_step = 0.1;  // a tenth of a radian (or of the torque scale) first
  // The slope at a trial point is the projection at the linearisation point, exact only to
  // first order in the step: a bracket that will not close within 10 trials is settled by its
  // best point with sufficient decrease.
  inner.max_line_search_evaluations = 10;
  inner.cancel = timed.stopFlag();
  bool callback_stop = false;
  inner.callback = [&](const IterationSummary& it) {
    const double energy = periodic.acceptedValue().net_work;
    summary.energy_history.push_back(energy);
    summary.gradient_norm_history.push_back(it.gradient_norm);
    summary.residual_history.push_back(periodic.acceptedResidual());
    if (!options.callback) return true;
    SolverProgress progress;
    progress.iteration = it.iteration;
    progress.energy_J = energy;
    progress.objective = it.cost;
    progress.gradient_norm = it.gradient_norm;
    progress.residual = periodic.acceptedResidual();
    progress.elapsed_seconds = elapsed();
    callback_stop = !options.callback(progress);
    return !callback_stop;
  };
  const MinimizerSummary s = minimize(timed, objective.metric(), y, inner);
  summary.iterations = s.iterations;
  summary.line_search_seconds = s.line_search_time_seconds;
  summary.final_gradient_norm = s.final_gradient_norm;
  summary.initial_gradient_norm = s.initial_gradient_norm;
  if (timed.pastDeadline() || s.reason == TerminationReason::kTimeLimit)
    return finish(SolverTermination::kTimeLimit, "time limit");
  if (s.reason == TerminationReason::kCancelled || timed.cancelled() || callback_stop)
    return finish(SolverTermination::kCancelled, "cancelled");
  switch (s.reason) {
    case TerminationReason::kConverged:
      return finish(SolverTermination::kConverged, s.message);
    case TerminationReason::kIterationLimit:
      return finish(SolverTermination::kIterationLimit, "max_iterations reached");
    case TerminationReason::kNonFinite: {
      // An integration that failed says why; else the start's restoration failed.
      const std::string& why = periodic.lastStatus().message;
      return finish(SolverTermination::kDiverged,
                    "the objective or its gradient is undefined at the periodic start" +
                        (why.empty() ? std::string(": its restoration stalled") : ": " + why));
    }
    default:
      return finish(SolverTermination::kStalled, s.message);
  }
}

}  // namespace

GaitSolverSummary solveGait(const GaitProblem& problem, const GaitSolverOptions& options,
                            GaitSolution& solution) {
  options.validate(*problem.model);
  checkSolution(problem, solution, ProblemField::kInitialGuess);
  if (!options.warm_start)
    return solveFrom(problem, options, solution, 0.0, options.max_iterations);
  // The cold start's scale: the projected gradient at the restored default guess (at the held
  // support ratio, else the guess's own). If that guess cannot be made periodic, the warm
  // start is measured against its own gradient as a cold start would be.
  const Stopwatch watch;
  GaitSolution cold =
      options.fixed_support_ratio
          ? defaultInitialGuess(problem, options.nodes, *options.fixed_support_ratio)
          : defaultInitialGuess(problem, options.nodes);
  GaitSolverOptions scale = options;
  scale.callback = nullptr;
  const GaitSolverSummary reference = solveFrom(problem, scale, cold, 0.0, 0);
  const bool found = reference.termination == SolverTermination::kIterationLimit &&
                     reference.initial_gradient_norm > 0.0;
  GaitSolverOptions rest = options;
  rest.max_time_seconds = options.max_time_seconds - watch.seconds();
  GaitSolverSummary summary =
      solveFrom(problem, rest, solution, found ? reference.initial_gradient_norm : 0.0,
                options.max_iterations);
  summary.total_seconds += reference.total_seconds;
  return summary;
}

}  // namespace gaitopt
