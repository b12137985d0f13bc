#include "core/solver/gait_solver.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "core/dynamics/energy.hpp"
#include "core/dynamics/impact_map.hpp"
#include "core/dynamics/workspace.hpp"
#include "core/problem/control_nodes.hpp"
#include "core/problem/landing_state.hpp"
#include "core/problem/problem_workspace.hpp"
#include "core/solver/adjoint_gradient.hpp"
#include "core/solver/periodic_objective.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// A guess close enough for the restoration to reach a periodic step: stance hip forward and
// knees slightly bent, the ballistic pre-landing velocity of the default guess.
GaitSolution nearGuess(const GaitProblem& p, int M) {
  GaitSolution guess = defaultInitialGuess(p, M, 0.7);
  guess.z0p.head(4) << -0.3, 0.15, 0.3, 0.15;  // left hip, left knee, right hip, right knee
  return guess;
}

// The option a bad GaitSolverOptions is rejected for; kSolution when none is.
ProblemField rejected(const GaitSolverOptions& o) {
  try {
    o.validate(*testing::fiveLinkRunner());
  } catch (const ProblemError& e) {
    return e.field();
  }
  return ProblemField::kSolution;
}

TEST(GaitSolverOptions, ValidateNamesTheField) {
  using F = ProblemField;
  GaitSolverOptions o;
  EXPECT_EQ(rejected(o), F::kSolution);
  o.nodes = 1;
  EXPECT_EQ(rejected(o), F::kNodes);
  o.nodes = GaitSolverOptions::kMaxNodes + 1;
  EXPECT_EQ(rejected(o), F::kNodes);
  o = {};
  o.torque_weight = -1.0;
  EXPECT_EQ(rejected(o), F::kTorqueWeight);
  o = {};
  o.max_time_seconds = 0.0;
  EXPECT_EQ(rejected(o), F::kMaxTime);
  o = {};
  o.max_corrections = 0;
  EXPECT_EQ(rejected(o), F::kMaxCorrections);
  o = {};
  o.restoration.tolerance = 0.0;
  EXPECT_EQ(rejected(o), F::kRestorationTolerance);
  o = {};
  o.physical.margin = 1.0;
  EXPECT_EQ(rejected(o), F::kConstraintMargin);
  for (double alpha : {-0.1, 0.0, 1.0, 1.5}) {
    o = {};
    o.fixed_support_ratio = alpha;
    EXPECT_EQ(rejected(o), F::kSupportRatio) << alpha;
  }
}

TEST(GaitSolver, BadInputThrowsNamingTheField) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  GaitSolverOptions o;
  o.nodes = 0;
  GaitSolution guess = defaultInitialGuess(p, 4);
  try {
    solveGait(p, o, guess);
    FAIL() << "expected ProblemError";
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.field(), ProblemField::kNodes);
  }
  o = {};
  guess.z0p.resize(3);
  try {
    solveGait(p, o, guess);
    FAIL() << "expected ProblemError";
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.field(), ProblemField::kInitialGuess);
    EXPECT_EQ(e.part(), 0);  // z0'
  }
  guess = defaultInitialGuess(p, 4);
  guess.z0p(p.nz0() - 1) = 1.0;
  EXPECT_THROW(solveGait(p, o, guess), ProblemError);
}

TEST(InitialGuess, PostureAndFlightAreAsDocumented) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  const GaitSolution g = defaultInitialGuess(p, 7, 0.6);
  ASSERT_EQ(g.z0p.size(), p.nz0());
  // The flight controls: the smoothstep swing's accelerations delta (6 - 12 t / T) / T^2 at the
  // nodes' times t = T - (1 - alpha) T tau_k, delta the reflected posture minus the posture.
  ProblemWorkspace ws(p);
  Eigen::VectorXd z0(p.nz);
  ASSERT_TRUE(landingState(p, ws, g.z0p, z0, nullptr));
  const int na = p.model->n_actuated;
  const Eigen::VectorXd delta = z0.segment(p.xf(), na) - z0.segment(p.xs(), na);
  for (int k = 0; k < 7; ++k) {
    const double t = 0.5 - 0.4 * 0.5 * k / 6.0;
    EXPECT_LT((g.V.row(k).tail(na).transpose() - delta * (6.0 - 12.0 * t / 0.5) / 0.25).norm(),
              1e-12);
  }
  // The support controls: the same swing at t = alpha T tau_k, plus the second derivative of
  // v0 t exp(-t / d), v0 the post-impact joint rates and d = alpha T / 3.
  const Eigen::VectorXd v0 = z0.segment(p.xsd(), na);
  const double d = 0.6 * 0.5 / 3.0;
  for (int k = 0; k < 7; ++k) {
    const double t = 0.6 * 0.5 * k / 6.0;
    const Eigen::VectorXd expected =
        delta * (6.0 - 12.0 * t / 0.5) / 0.25 + v0 * (t / d - 2.0) / d * std::exp(-t / d);
    EXPECT_LT((g.V.row(k).head(na).transpose() - expected).norm(), 1e-12 * (1 + expected.norm()));
  }
  EXPECT_DOUBLE_EQ(g.z0p(p.nz0() - 1), 0.6);
  EXPECT_DOUBLE_EQ(g.z0p(p.ns + 5), 1.0);                        // S / T [m/s]
  EXPECT_NEAR(g.z0p(p.ns + 6), -0.5 * 9.81 * 0.4 * 0.5, 1e-12);  // g (1 - alpha) T / 2
  EXPECT_LT(g.z0p(0), 0.0);                                      // stance hip swung forward
  EXPECT_GT(g.z0p(2), 0.0);                                      // other hip backward
  const Eigen::MatrixXd V = resampleControls(Eigen::MatrixXd::Constant(3, 2, 5.0), 9);
  EXPECT_EQ(V, Eigen::MatrixXd::Constant(9, 2, 5.0));
}

// The restoration reaches a periodic step (|c| < 1e-6), and on it the laws of the step hold:
// with regeneration, the net actuator work equals the kinetic energy lost at landing (the stance
// foot does no work). Tolerance 1e-3 of the step's scale, the pre-impact kinetic energy.
TEST(ContinuityRestoration, ReachesAPeriodicStepWhoseWorkEqualsTheImpactLoss) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  const int M = 10;
  AdjointOptions options;
  options.rtol = options.atol = options.rtol_adjoint = options.atol_adjoint = 1e-10;
  AdjointGradient adjoint(p, M, options);
  GaitObjective objective(adjoint, 16.0);  // the solver's default scale, 4 / T^2 [rad/s^2]
  const GaitSolution guess = nearGuess(p, M);
  Eigen::VectorXd y = objective.pack(guess.z0p, guess.V);
  RestorationOptions ro;
  ro.max_iterations = 60;
  const RestorationSummary r = restoreContinuity(objective, y, ro);
  EXPECT_GT(r.initial_residual, 1.0);
  ASSERT_LT(r.final_residual, 1e-6) << r.message;

  Eigen::VectorXd z0p;
  Eigen::MatrixXd V;
  objective.unpack(y, z0p, V);
  ObjectiveValue value;
  ASSERT_TRUE(adjoint.evaluate(z0p, V, value).ok);
  ProblemWorkspace ws(p);
  Eigen::VectorXd z0(p.nz);
  ASSERT_TRUE(landingState(p, ws, z0p, z0, nullptr));
  const Eigen::VectorXd x_land = z0.segment(p.xf(), p.nq);
  const Eigen::VectorXd xd_pre = z0.segment(p.xfd(), p.nq);
  const double ke_pre = kineticEnergy(*p.model, ws.dynamics, x_land, xd_pre);
  const double ke_post = kineticEnergy(*p.model, ws.dynamics, x_land, ws.impact.xd_post);
  const double loss = ke_pre - ke_post;
  EXPECT_GE(loss, 0.0);
  EXPECT_NEAR(value.net_work, loss, 1e-3 * ke_pre)
      << "E " << value.net_work << " J, impact loss " << loss << " J";
}

// Far from continuity the restoration's Jacobians are coarse (costates at 1e-5), and it still
// ends on the Jacobian at the adjoint's own tolerance, bit for bit the one a take-off Jacobian
// solve gives at its final point, also when it stops where its first, coarse Jacobian was
// taken; without the coarse stage it reaches continuity as well, in as many steps or within
// two of them.
TEST(ContinuityRestoration, EndsOnTheExactJacobianAfterCoarseOnes) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  const int M = 10;
  AdjointOptions options;  // the solver's defaults
  options.rtol = options.atol = 1e-12;
  options.jacobian_tolerance = 1e-8;
  AdjointGradient adjoint(p, M, options);
  GaitObjective objective(adjoint, 16.0);
  const GaitSolution guess = nearGuess(p, M);
  RestorationOptions coarse;
  coarse.max_iterations = 60;
  RestorationOptions exact = coarse;
  exact.far_jacobian_tolerance = 0.0;
  Eigen::VectorXd y = objective.pack(guess.z0p, guess.V);
  const RestorationSummary r = restoreContinuity(objective, y, coarse);
  ASSERT_TRUE(r.converged()) << r.message;
  EXPECT_GT(r.initial_residual, 1e-3);  // the coarse stage ran
  Eigen::MatrixXd J;
  ASSERT_TRUE(objective.takeoffJacobian(y, J).ok);
  EXPECT_EQ(J, r.jacobian);
  EXPECT_EQ(adjoint.lastTakeoffResidual().norm(), r.final_residual);
  // Started at continuity, the first Jacobian is coarse (nothing is known of ||c|| yet): the
  // stop takes the exact one at the same point.
  Eigen::VectorXd y_again = y;
  const RestorationSummary again = restoreContinuity(objective, y_again, coarse);
  ASSERT_TRUE(again.converged()) << again.message;
  EXPECT_EQ(again.iterations, 0);
  EXPECT_EQ(again.jacobian_evaluations, 2);
  EXPECT_EQ(y_again, y);
  EXPECT_EQ(again.jacobian, J);

  Eigen::VectorXd y_exact = objective.pack(guess.z0p, guess.V);
  const RestorationSummary e = restoreContinuity(objective, y_exact, exact);
  ASSERT_TRUE(e.converged()) << e.message;
  std::printf(
      "restoration steps: %d with coarse Jacobians far from continuity (%.2f s), %d "
      "without (%.2f s)\n",
      r.iterations, r.seconds, e.iterations, e.seconds);
  EXPECT_LE(std::abs(r.iterations - e.iterations), 2);
}

// A trial point restored with coarse first corrections ends at the objective's full accuracy:
// its residual is within the tolerance and its objective is that of a full-accuracy solve at
// the restored point, bit for bit; without the coarse stage it ends at the same point to well
// within the tolerance's scale.
TEST(PeriodicObjective, CoarseCorrectionsEndAtFullAccuracy) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  const int M = 10;
  AdjointOptions options;
  options.rtol = options.atol = 1e-12;  // the solver's
  options.rtol_adjoint = options.atol_adjoint = 1e-10;
  options.jacobian_tolerance = 1e-8;
  AdjointGradient adjoint(p, M, options);
  GaitObjective objective(adjoint, 16.0);
  const GaitSolution guess = nearGuess(p, M);
  Eigen::VectorXd y = objective.pack(guess.z0p, guess.V);
  RestorationOptions ro;
  ro.max_iterations = 60;
  ro.tolerance = 1e-8;
  ASSERT_LT(restoreContinuity(objective, y, ro).final_residual, 1e-8);

  // A step along the controls that leaves the manifold by ||c|| ~ 1e-2 or more.
  Eigen::VectorXd step = Eigen::VectorXd::Zero(y.size());
  step.tail(M * p.nv()).setConstant(0.2);
  double f_step = 0.0;
  ASSERT_TRUE(objective.evaluate(y + step, &f_step, nullptr));
  const double off = adjoint.lastTakeoffResidual().norm();
  EXPECT_GT(off, 1e-2);  // so the coarse stage (above 1e-4) is used
  EXPECT_LT(off, 1.0);
  Eigen::VectorXd restored[2];
  for (int coarse = 0; coarse < 2; ++coarse) {
    PeriodicObjectiveOptions po;
    po.tolerance = 1e-7;
    po.coarse_tolerance = coarse ? 1e-9 : 0.0;
    PeriodicObjective periodic(objective, po);
    ASSERT_TRUE(periodic.linearise(y).ok);
    Eigen::VectorXd x = y + step;
    double f = 0.0;
    ASSERT_TRUE(periodic.retract(x, &f, nullptr)) << periodic.lastStatus().message;
    EXPECT_GT(periodic.stats().residual_evaluations, 2);  // it did correct
    EXPECT_LE(periodic.acceptedResidual(), 1e-7);
    double exact = 0.0;
    ASSERT_TRUE(objective.evaluate(x, &exact, nullptr));
    EXPECT_EQ(f, exact);
    EXPECT_LE(adjoint.lastTakeoffResidual().norm(), 1e-7);
    restored[coarse] = x;
  }
  EXPECT_LT((restored[0] - restored[1]).norm(), 1e-5 * restored[0].norm());
}

// Cancellation from another thread and the time limit are both honoured within 1 s.
// A warm start from a converged result stops at once at the same step, and a neighbouring
// gait (stride + 5 %) warm-started from it needs at most a third of its cold start's
// iterations: both tests measure the gradient on the cold start's scale (warm_start).
// The solver's continuity residual is that of the support phase's two parts meeting at tau_m;
// at the optimum eq. 20's take-off residual, of one support arc from landing, is as small
// (measured 6.0e-8 and 8.9e-8).
TEST(GaitSolver, AWarmStartFromAnOptimumStopsThereAndANeighbourFollowsQuickly) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  GaitSolverOptions o;
  GaitSolution optimum = defaultInitialGuess(p, o.nodes);
  const GaitSolverSummary cold = solveGait(p, o, optimum);
  ASSERT_TRUE(cold.converged()) << cold.fullReport();
  {
    AdjointOptions one_sided;
    one_sided.rtol = one_sided.atol = o.integration_tolerance;
    one_sided.two_sided_support = false;
    AdjointGradient adjoint(p, o.nodes, one_sided);
    ObjectiveValue value;
    ASSERT_TRUE(adjoint.evaluate(optimum.z0p, optimum.V, value).ok);
    std::printf("continuity at the optimum: two-sided %.2e, eq. 20's %.2e\n", cold.final_residual,
                value.residual_norm);
    EXPECT_LT(value.residual_norm, o.continuity_tolerance);
  }

  o.warm_start = true;
  GaitSolution again = optimum;
  const GaitSolverSummary warm = solveGait(p, o, again);
  std::printf("cold: %s\nwarm from it: %s\n", cold.briefReport().c_str(),
              warm.briefReport().c_str());
  ASSERT_TRUE(warm.converged()) << warm.fullReport();
  EXPECT_LE(warm.iterations, 3);
  // The warm start restores its start further (to the restoration's 1e-8 from the cold end's
  // ||c|| up to 1e-7): along the normal the objective moves by about |multipliers| ||c||,
  // 15 x 5e-8 here, a few parts in 1e-6 of it.
  EXPECT_NEAR(warm.final_objective, cold.final_objective, 1e-5 * cold.final_objective);
  EXPECT_NEAR(warm.final_energy, cold.final_energy, 1e-6);  // [J]
  EXPECT_NEAR(warm.support_ratio, cold.support_ratio, 1e-6);
  EXPECT_LT(warm.final_residual, o.continuity_tolerance);

  GaitSpec spec = testing::fiveLinkRunningSpec();
  spec.stride *= 1.05;
  const GaitProblem q = makeGaitProblem(testing::fiveLinkRunner(), spec);
  o.warm_start = false;
  GaitSolution from_guess = defaultInitialGuess(q, o.nodes);
  const GaitSolverSummary neighbour_cold = solveGait(q, o, from_guess);
  o.warm_start = true;
  GaitSolution from_optimum = optimum;
  const GaitSolverSummary neighbour_warm = solveGait(q, o, from_optimum);
  std::printf("neighbour cold: %s\nneighbour warm: %s\n", neighbour_cold.briefReport().c_str(),
              neighbour_warm.briefReport().c_str());
  ASSERT_TRUE(neighbour_cold.converged()) << neighbour_cold.fullReport();
  ASSERT_TRUE(neighbour_warm.converged()) << neighbour_warm.fullReport();
  EXPECT_LE(3 * neighbour_warm.iterations, neighbour_cold.iterations);
  EXPECT_LT(neighbour_warm.final_residual, o.continuity_tolerance);
}

// At a loose integration tolerance the forward solve's own error puts a floor under ||c||: any
// change of the step sequence moves c by its global error, about 3e-7 at 1e-9 here, above the
// trial points' 1e-7 goal. Restorations that stall there but within continuity_tolerance count
// (PeriodicObjectiveOptions::acceptable_residual); before, these three jobs failed at their
// start (the restoration of their first trial point stalled).
TEST(GaitSolver, ALooseIntegrationToleranceStillConverges) {
  GaitSolverOptions o;
  o.nodes = 4;
  o.integration_tolerance = 1e-9;
  o.adjoint_tolerance = 1e-8;
  o.gradient_tolerance = 0.5;
  o.max_iterations = 50;
  for (const auto& [stride, period] : {std::pair{0.5, 0.52}, {0.51, 0.52}, {0.53, 0.5}}) {
    GaitSpec spec = testing::fiveLinkRunningSpec();
    spec.stride = stride;
    spec.period = period;
    const GaitProblem q = makeGaitProblem(testing::fiveLinkRunner(), spec);
    GaitSolution guess = defaultInitialGuess(q, o.nodes);
    const GaitSolverSummary s = solveGait(q, o, guess);
    SCOPED_TRACE("stride " + std::to_string(stride) + " m, period " + std::to_string(period));
    EXPECT_TRUE(s.converged()) << s.fullReport();
    EXPECT_LE(s.final_residual, o.continuity_tolerance);
  }
}

// The solver checks its cancel flag and clock between integration steps; the sanitizers
// (make test-sanitize) make each step longer, ThreadSanitizer 5 to 15 times, AddressSanitizer
// 2 to 3 times, and so the second allowed.
#if defined(__SANITIZE_THREAD__)
constexpr double kSecond = 15.0;
#elif defined(__SANITIZE_ADDRESS__)
constexpr double kSecond = 5.0;
#else
constexpr double kSecond = 1.0;
#endif

// Convergence tests it cannot meet: the solve runs until stopped (the default ones end the
// five-link solve in about two seconds).
GaitSolverOptions neverConverging() {
  GaitSolverOptions o;
  o.gradient_tolerance = 1e-14;
  o.function_tolerance = 0.0;
  return o;
}

TEST(GaitSolver, CancellationAndTimeLimitWithinOneSecond) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  {
    std::atomic<bool> cancel{false};
    GaitSolverOptions o = neverConverging();
    o.cancel = &cancel;
    GaitSolution guess = nearGuess(p, o.nodes);
    Clock::time_point raised;
    std::thread canceller([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(1500));
      raised = Clock::now();
      cancel = true;
    });
    const GaitSolverSummary s = solveGait(p, o, guess);
    const double late = secondsSince(raised);
    canceller.join();
    EXPECT_EQ(s.termination, SolverTermination::kCancelled) << s.fullReport();
    EXPECT_LT(late, kSecond);
  }
  {
    GaitSolverOptions o = neverConverging();
    o.max_time_seconds = 2.0;
    GaitSolution guess = nearGuess(p, o.nodes);
    const auto start = Clock::now();
    const GaitSolverSummary s = solveGait(p, o, guess);
    EXPECT_EQ(s.termination, SolverTermination::kTimeLimit) << s.fullReport();
    EXPECT_LT(secondsSince(start), o.max_time_seconds + kSecond);
  }
  {
    GaitSolverOptions o;
    int calls = 0;
    o.callback = [&](const SolverProgress&) { return ++calls < 3; };
    GaitSolution guess = nearGuess(p, o.nodes);
    const GaitSolverSummary s = solveGait(p, o, guess);
    EXPECT_EQ(s.termination, SolverTermination::kCancelled);
    EXPECT_EQ(calls, 3);
    EXPECT_EQ(s.iterations, 3);
    // A cancelled solve reports its last accepted iterate, a periodic step, as the result.
    ASSERT_EQ(s.energy_history.size(), 3u);
    EXPECT_EQ(s.final_energy, s.energy_history.back());
    EXPECT_EQ(s.final_residual, s.residual_history.back());
    EXPECT_LT(s.final_residual, o.continuity_tolerance);
    EXPECT_GT(s.final_objective, 0.0);
  }
}

}  // namespace
}  // namespace gaitopt
