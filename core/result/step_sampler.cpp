#include "core/result/step_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "core/dynamics/energy.hpp"
#include "core/dynamics/hybrid_dynamics.hpp"
#include "core/dynamics/impact_map.hpp"
#include "core/problem/bolza_dynamics.hpp"
#include "core/problem/control_nodes.hpp"
#include "core/problem/landing_state.hpp"
#include "core/problem/problem_workspace.hpp"
#include "core/result/step_validity.hpp"
#include "core/solver/sundials_handles.hpp"

namespace gaitopt {
namespace {

constexpr int kMinPhaseSamples = StepSamplerOptions::kMinSamples / 2;
constexpr long kMaxSteps = 1000000;  // CVODES's step limit, far above what a step needs

using sundials::view;

// What the CVODES callbacks read and write.
struct CallbackData {
  CallbackData(const GaitProblem& problem, ProblemWorkspace& workspace,
               const Eigen::MatrixXd& controls)
      : p(problem), ws(workspace), V(controls), v(Eigen::VectorXd::Zero(problem.nv())) {}
  const GaitProblem& p;
  ProblemWorkspace& ws;
  const Eigen::MatrixXd& V;
  Eigen::VectorXd v;
  std::string dynamics_message, cvodes_message;

  void noteDynamicsFailure(double tau) {
    if (!dynamics_message.empty()) return;
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "dynamics failed at tau = %.6g", tau);
    dynamics_message = buffer;
  }
};

int rhs(sunrealtype tau, N_Vector y, N_Vector ydot, void* user) {
  auto& d = *static_cast<CallbackData*>(user);
  Eigen::Map<Eigen::VectorXd> f = view(ydot);
  interpolateControls(d.V, tau, d.v);
  if (!bolzaDynamics(d.p, d.ws, view(y), d.v, f, nullptr, nullptr)) {
    d.noteDynamicsFailure(tau);
    return 1;  // recoverable: CVODES retries with a smaller step
  }
  return 0;
}

// The work quadratures: the net work f0 of eq. 18, then each joint's share of it [W per unit
// tau]; their integrals over tau in [0, 1] are works [J].
int quadrature(sunrealtype tau, N_Vector y, N_Vector qdot, void* user) {
  auto& d = *static_cast<CallbackData*>(user);
  const GaitProblem& p = d.p;
  const Eigen::Map<Eigen::VectorXd> z = view(y);
  Eigen::Map<Eigen::VectorXd> q = view(qdot);
  const int na = p.model->n_actuated;
  const double alpha = z(p.alpha());
  interpolateControls(d.V, tau, d.v);
  if (!phaseDynamics(p, d.ws, z, d.v, false)) {
    d.noteDynamicsFailure(tau);
    return 1;
  }
  q(0) = netWorkIntegrand(p, d.ws, z, nullptr, nullptr);
  q.tail(na) = p.period * (alpha * z.segment(p.xsd(), na).cwiseProduct(d.ws.support.n) +
                           (1.0 - alpha) * z.segment(p.xfd(), na).cwiseProduct(d.ws.flight.n));
  return q.allFinite() ? 0 : 1;
}

void errorHandler(int /*code*/, const char* module, const char* function, char* msg, void* user) {
  static_cast<CallbackData*>(user)->cvodes_message =
      std::string(module) + "::" + function + ": " + msg;
}

[[noreturn]] void integrationFailure(const std::string& what, int flag, const CallbackData& d) {
  std::string message = "the step cannot be integrated: " + what;
  if (flag < 0) message += ": " + sundials::flagName(flag);
  if (!d.dynamics_message.empty()) message += " (" + d.dynamics_message + ")";
  if (!d.cvodes_message.empty()) message += " [" + d.cvodes_message + "]";
  throw ProblemError(ProblemField::kSolution, message);
}

// z on tau in [0, 1] from z(0) = z0, by the forward solves' integrator
// (sundials::makeStateCvode, as in core/solver/adjoint_gradient, without checkpoints):
// z at the increasing `taus` (taus[0] = 0, the last 1) into the columns of Z, and the work
// quadratures (1 + N) at tau = 1 into `work` [J], integrated with the state under the same
// error control.
void integrateStep(CallbackData& d, double tolerance, const Eigen::VectorXd& z0,
                   const std::vector<double>& taus, Eigen::MatrixXd& Z, Eigen::VectorXd& work) {
  const int nz = d.p.nz;
  const int nw = 1 + d.p.model->n_actuated;
  // Created in this order and freed in reverse (sundials_handles.hpp), also on a throw.
  sundials::Context ctx;
  sundials::Vector y, q;
  sundials::NonlinearSolver nls;
  sundials::Cvode mem;
  try {
    ctx = sundials::makeContext();
    y = sundials::makeVector(nz, ctx.get());
    q = sundials::makeVector(nw, ctx.get());
    nls = sundials::makeFixedPointSolver(y.get(), ctx.get());
    mem = sundials::makeStateCvode(ctx.get());
  } catch (const std::runtime_error& e) {
    integrationFailure(e.what(), 0, d);
  }
  view(y.get()) = z0;
  auto check = [&](int flag, const char* call) {
    if (flag < 0) integrationFailure(call, flag, d);
  };
  check(CVodeInit(mem.get(), &rhs, 0.0, y.get()), "CVodeInit");
  check(CVodeSetUserData(mem.get(), &d), "CVodeSetUserData");
  check(CVodeSetErrHandlerFn(mem.get(), &errorHandler, &d), "CVodeSetErrHandlerFn");
  check(CVodeSStolerances(mem.get(), tolerance, tolerance), "CVodeSStolerances");
  check(CVodeSetMaxNumSteps(mem.get(), kMaxSteps), "CVodeSetMaxNumSteps");
  check(CVodeSetNonlinearSolver(mem.get(), nls.get()), "CVodeSetNonlinearSolver");
  check(CVodeQuadInit(mem.get(), &quadrature, q.get()), "CVodeQuadInit");
  check(CVodeQuadSStolerances(mem.get(), tolerance, tolerance), "CVodeQuadSStolerances");
  check(CVodeSetQuadErrCon(mem.get(), SUNTRUE), "CVodeSetQuadErrCon");
  check(CVodeSetStopTime(mem.get(), 1.0), "CVodeSetStopTime");

  Z.col(0) = z0;
  sunrealtype tau = 0.0;
  for (size_t k = 1; k < taus.size(); ++k) {
    // CV_NORMAL: CVODES steps past taus[k] and interpolates there, to the tolerance.
    const int flag = CVode(mem.get(), taus[k], y.get(), &tau, CV_NORMAL);
    if (flag < 0) {
      char where[64];
      std::snprintf(where, sizeof(where), "CVode failed at tau = %.6g", tau);
      integrationFailure(where, flag, d);
    }
    Z.col(static_cast<Eigen::Index>(k)) = view(y.get());
  }
  check(CVodeGetQuad(mem.get(), &tau, q.get()), "CVodeGetQuad");
  work = view(q.get());
  if (!Z.allFinite() || !work.allFinite()) integrationFailure("non-finite state or work", 0, d);
}

void requireDynamics(bool ok, const char* phase, double t) {
  if (ok) return;
  char buffer[96];
  std::snprintf(buffer, sizeof(buffer), "the %s dynamics failed at the sample t = %.6g s", phase,
                t);
  throw ProblemError(ProblemField::kSolution, buffer);
}

// a's figures averaged with b's, under `name`.
JointMetrics average(const JointMetrics& a, const JointMetrics& b, std::string name) {
  JointMetrics m;
  m.joint = std::move(name);
  m.peak_velocity = 0.5 * (a.peak_velocity + b.peak_velocity);
  m.peak_torque = 0.5 * (a.peak_torque + b.peak_torque);
  m.peak_power_positive = 0.5 * (a.peak_power_positive + b.peak_power_positive);
  m.peak_power_negative = 0.5 * (a.peak_power_negative + b.peak_power_negative);
  m.mean_power = 0.5 * (a.mean_power + b.mean_power);
  return m;
}

}  // namespace

void StepSamplerOptions::validate() const {
  if (samples < kMinSamples || samples > kMaxSamples)
    throw ProblemError(ProblemField::kSamples, "must be in [" + std::to_string(kMinSamples) + ", " +
                                                   std::to_string(kMaxSamples) + "]");
  if (!(integration_tolerance > 0.0) || !std::isfinite(integration_tolerance))
    throw ProblemError(ProblemField::kIntegrationTolerance, "must be positive and finite");
}

StepResult sampleStep(const GaitProblem& problem, const GaitSolution& solution,
                      const StepSamplerOptions& options) {
  const Model& model = *problem.model;
  const int na = model.n_actuated;
  const int ns = problem.ns;
  const int nq = problem.nq;
  options.validate();
  checkSolution(problem, solution, ProblemField::kSolution);
  const double alpha = solution.z0p(problem.nz0() - 1);

  ProblemWorkspace ws(problem);
  Eigen::VectorXd z0(problem.nz);
  if (!landingState(problem, ws, solution.z0p, z0, nullptr) || !z0.allFinite())
    throw ProblemError(ProblemField::kSolution, "the landing state (eq. 22-25) cannot be computed");

  // Sample grid: support i / (n_s - 1) and flight k / (n_f - 1) on tau, both with 0 and 1.
  // Equal fractions give the same double, so the merged list has each output tau once.
  const double T = problem.period;
  const double Ts = alpha * T;          // take-off time [s]
  const double Tf = (1.0 - alpha) * T;  // flight duration [s]
  const int n_support = std::clamp(static_cast<int>(std::lround(options.samples * alpha)),
                                   kMinPhaseSamples, options.samples - kMinPhaseSamples);
  const int n_flight = options.samples - n_support;
  auto supportTau = [&](int i) { return static_cast<double>(i) / (n_support - 1); };
  auto flightTau = [&](int k) { return static_cast<double>(k) / (n_flight - 1); };
  std::vector<double> taus;
  taus.reserve(options.samples);
  for (int i = 0; i < n_support; ++i) taus.push_back(supportTau(i));
  for (int k = 0; k < n_flight; ++k) taus.push_back(flightTau(k));
  std::sort(taus.begin(), taus.end());
  taus.erase(std::unique(taus.begin(), taus.end()), taus.end());
  auto column = [&](double tau) {
    return static_cast<Eigen::Index>(std::lower_bound(taus.begin(), taus.end(), tau) -
                                     taus.begin());
  };

  CallbackData data(problem, ws, solution.V);
  Eigen::MatrixXd Z(problem.nz, static_cast<Eigen::Index>(taus.size()));
  Eigen::VectorXd work(1 + na);
  integrateStep(data, options.integration_tolerance, z0, taus, Z, work);

  StepResult result;
  result.stride = problem.stride;
  result.period = T;
  result.support_ratio = alpha;
  result.takeoff_time = Ts;
  result.samples.reserve(options.samples);
  Eigen::VectorXd v(problem.nv());
  for (int i = 0; i < n_support; ++i) {
    const double tau = supportTau(i);
    const auto z = Z.col(column(tau));
    interpolateControls(solution.V, tau, v);
    StepSample s;
    s.t = Ts * tau;  // exactly Ts at take-off (tau = 1)
    s.phase = StepPhase::kSupport;
    requireDynamics(
        supportHybridDynamics(model, ws.dynamics, problem.stance, z.segment(problem.xs(), ns),
                              z.segment(problem.xsd(), ns), v.head(na), ws.support),
        "support", s.t);
    s.q = ws.support.x;
    s.qd = ws.support.xd;
    s.qdd = ws.support.xdd;
    s.tau = ws.support.n;
    s.power = s.qd.head(na).cwiseProduct(s.tau);
    s.grf = ws.support.grf;
    result.samples.push_back(std::move(s));
  }
  for (int j = 0; j < n_flight; ++j) {
    const int k = n_flight - 1 - j;  // flight runs backward in tau
    const double tau = flightTau(k);
    const auto z = Z.col(column(tau));
    interpolateControls(solution.V, tau, v);
    StepSample s;
    // T - Tf tau, with the ends exact: the take-off instant equals the last support sample's.
    s.t = j == 0 ? Ts : (k == 0 ? T : T - Tf * tau);
    s.phase = StepPhase::kFlight;
    const auto x = z.segment(problem.xf(), nq);
    const auto xd = z.segment(problem.xfd(), nq);
    requireDynamics(flightHybridDynamics(model, ws.dynamics, x, xd, v.tail(na), ws.flight),
                    "flight", s.t);
    s.q = x;
    s.qd = xd;
    s.qdd = ws.flight.xdd;
    s.tau = ws.flight.n;
    s.power = s.qd.head(na).cwiseProduct(s.tau);
    result.samples.push_back(std::move(s));
  }

  // The landing at t = T: configuration and velocity of the last flight sample (tau = 0).
  const StepSample& last = result.samples.back();
  if (!impactMap(model, ws.dynamics, problem.landing, last.q, last.qd, ws.impact))
    throw ProblemError(ProblemField::kSolution, "the impact map at the landing failed");
  StepImpact& impact = result.impact;
  impact.pre_qd = last.qd;
  impact.post_qd = ws.impact.xd_post;
  impact.impulse = ws.impact.impulse;
  // KE(pre) - KE(post) is the kinetic energy of the velocity jump (xd_post is H-orthogonal to
  // it, as Jc xd_post = 0): the same in exact arithmetic, but without the cancellation of two
  // large energies when the loss is near zero, and never negative.
  impact.energy_loss_J = kineticEnergy(model, ws.dynamics, last.q, impact.pre_qd - impact.post_qd);

  StepMetrics& metrics = result.metrics;
  metrics.energy_J = work(0);
  metrics.mean_power_W = metrics.energy_J / T;
  metrics.cost_of_transport =
      metrics.energy_J / (model.total_mass * model.gravity_W.norm() * problem.stride);
  metrics.impact_loss_J = impact.energy_loss_J;
  // Trapezoid on the samples: |power| has kinks where a joint's power changes sign, which a
  // quadrature under error control would resolve with many tiny steps for a figure that only
  // serves as a scale. The take-off pair is a zero-width interval, so the power's jump there
  // costs nothing.
  for (size_t k = 0; k + 1 < result.samples.size(); ++k) {
    const StepSample& a = result.samples[k];
    const StepSample& b = result.samples[k + 1];
    metrics.abs_work_J += 0.5 * (b.t - a.t) * (a.power.lpNorm<1>() + b.power.lpNorm<1>());
  }
  metrics.joints.resize(na);
  for (int j = 0; j < na; ++j) {
    JointMetrics& m = metrics.joints[j];
    m.joint = model.coordinate_names[j];
    for (const StepSample& s : result.samples) {
      m.peak_velocity = std::max(m.peak_velocity, std::abs(s.qd(j)));
      m.peak_torque = std::max(m.peak_torque, std::abs(s.tau(j)));
      m.peak_power_positive = std::max(m.peak_power_positive, s.power(j));
      m.peak_power_negative = std::min(m.peak_power_negative, s.power(j));
    }
    m.mean_power = work(1 + j) / T;
  }
  // Entry j: joint j averaged with its mirror joint (over two steps each actuator does both
  // legs' parts), in actuated order like `joints`, named "joint/mirror" ("left_hip/right_hip",
  // "right_hip/left_hip"); a joint that mirrors to itself keeps its name and figures.
  metrics.left_right_mean.reserve(na);
  for (int j = 0; j < na; ++j) {
    const int m = problem.mirror[j];
    metrics.left_right_mean.push_back(
        average(metrics.joints[j], metrics.joints[m],
                m == j ? model.coordinate_names[j]
                       : model.coordinate_names[j] + "/" + model.coordinate_names[m]));
  }

  result.validity = checkValidity(problem, result, options.friction_coefficient);
  return result;
}

}  // namespace gaitopt
