#include "core/solver/adjoint_gradient.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <thread>

#include "core/problem/bolza_dynamics.hpp"
#include "core/problem/control_nodes.hpp"
#include "core/problem/gait_problem.hpp"
#include "core/problem/landing_state.hpp"
#include "core/problem/physical_constraints.hpp"
#include "core/problem/problem_workspace.hpp"
#include "core/problem/takeoff_continuity.hpp"
#include "core/solver/gait_solver.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

// Small smooth joint accelerations on the nodes, of the given amplitude [rad/s^2].
Eigen::MatrixXd testControls(const GaitProblem& p, int M, double amplitude = 5.0) {
  Eigen::MatrixXd V(M, p.nv());
  for (int k = 0; k < M; ++k) {
    const double tau = static_cast<double>(k) / (M - 1);
    for (int j = 0; j < p.nv(); ++j) V(k, j) = amplitude * std::sin(2.0 * M_PI * tau + 0.7 * j);
  }
  return V;
}

double objective(AdjointGradient& solver, const Eigen::VectorXd& z0p, const Eigen::MatrixXd& V) {
  ObjectiveValue value;
  const AdjointStatus status = solver.evaluate(z0p, V, value);
  EXPECT_TRUE(status.ok) << status.message;
  return value.objective;
}

// The adjoint gradient against central finite differences of the whole
// objective J, relative error below 3e-6 on every component of z0' and along 10 random control
// directions (the worst is 9.4e-7, the ground-force penalty's, the others' below 1.3e-7; up to
// 7e-6 before the integrations restarted at the control nodes). Error measure: |adjoint - fd| /
// max(|fd|, floor), with the absolute floor 1e-2 of the largest |dJ/dz0'| component: components
// that small are compared absolutely against it, because the FD noise of the objective (about 1e-13
// of J, amplified by the unstable step) is about 1e-8 of the largest component and dominates the
// relative error of a small one.
struct GradientCase {
  double torque_weight = 0.0;
  CostType cost = CostType::kNetWork;
  PhysicalConstraints physical = {};                        // none by default
  double takeoff_weight = AdjointOptions{}.penalty_weight;  // W
  double control_amplitude = 5.0;                           // of testControls [rad/s^2]
  // Relative FD step. Every derivative is Richardson's extrapolation of central differences at
  // h and 2h (truncation O(h^4)), so that h can be large enough for the noise of the adaptive
  // integrator (not smooth in its inputs) to stay far below 3e-6 of the derivative.
  double fd_step = 1e-3;
  int nodes = 10;                                            // M
  double adjoint_tolerance = AdjointOptions{}.rtol_adjoint;  // rtol = atol of the costate
  // Control directions: white noise over the nodes, or smooth (three sine modes in tau).
  bool smooth_directions = false;
  bool two_sided = true;  // AdjointOptions::two_sided_support
  GaitProblem problem = testing::fiveLinkRunningProblem();
};

void checkGradient(const GradientCase& test) {
  const GaitProblem& p = test.problem;
  const int M = test.nodes;
  AdjointOptions options;
  options.torque_weight = test.torque_weight;
  options.cost.type = test.cost;
  options.physical = test.physical;
  options.penalty_weight = test.takeoff_weight;
  options.rtol_adjoint = options.atol_adjoint = test.adjoint_tolerance;
  options.two_sided_support = test.two_sided;
  AdjointGradient solver(p, M, options);
  // The finite differences need tighter tolerances than the adjoint: an adaptive integrator's
  // error is not smooth in the inputs, and the open-loop unstable step amplifies it (at 1e-10
  // and h = 1e-6 the FD noise alone reached 1e-1 relative on small components). At 1e-13 one
  // direction of the 3D biped's physical penalty came within 1 % of the bound under ASan's
  // rounding (with a bound of 1e-5 then); at 1e-14 the worst error of every case is below
  // 1.1e-6.
  AdjointOptions fd_options = options;
  fd_options.rtol = fd_options.atol = 1e-14;
  AdjointGradient fd_solver(p, M, fd_options);
  const double hrel = test.fd_step;
  const Eigen::VectorXd z0p = testing::runningTestPoint(p);
  const Eigen::MatrixXd V = testControls(p, M, test.control_amplitude);

  ObjectiveValue value;
  Eigen::VectorXd g_z0p;
  Eigen::MatrixXd g_V;
  const auto start = std::chrono::steady_clock::now();
  const AdjointStatus status = solver.evaluate(z0p, V, value, g_z0p, g_V);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(status.ok) << status.message;
  std::printf(
      "J = %.9g J (net work %.9g J, penalty %.9g J, regularisation %.9g J, physical penalty "
      "%.9g J, |c| = %.6g); forward+backward %.2f ms (%ld forward, %ld backward steps)\n",
      value.objective, value.net_work, value.penalty, value.regularisation, value.physical_penalty,
      value.residual_norm, 1e3 * seconds, solver.stats().forward_steps,
      solver.stats().backward_steps);

  const double floor = 1e-2 * g_z0p.cwiseAbs().maxCoeff();
  double worst = 0.0;
  for (int i = 0; i < p.nz0(); ++i) {
    const double h = hrel * std::max(1.0, std::abs(z0p(i)));
    auto central = [&](double step) {
      Eigen::VectorXd zp = z0p, zm = z0p;
      zp(i) += step;
      zm(i) -= step;
      return (objective(fd_solver, zp, V) - objective(fd_solver, zm, V)) / (2.0 * step);
    };
    const double fd = (4.0 * central(h) - central(2.0 * h)) / 3.0;
    const double err = std::abs(g_z0p(i) - fd) / std::max(std::abs(fd), floor);
    worst = std::max(worst, err);
    std::printf("  dJ/dz0'[%2d] adjoint % .10e  fd % .10e  rel %.2e\n", i, g_z0p(i), fd, err);
    EXPECT_LT(err, 3e-6) << "component " << i;
  }

  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (int d = 0; d < 10; ++d) {
    Eigen::MatrixXd dir = Eigen::MatrixXd::Zero(M, p.nv());
    for (int j = 0; j < p.nv(); ++j) {
      if (!test.smooth_directions) {
        for (int k = 0; k < M; ++k) dir(k, j) = normal(rng);
        continue;
      }
      for (int mode = 1; mode <= 3; ++mode) {
        const double amplitude = normal(rng), phase = normal(rng);
        for (int k = 0; k < M; ++k)
          dir(k, j) += amplitude * std::sin(mode * M_PI * k / (M - 1.0) + phase);
      }
    }
    const double h = hrel * std::max(1.0, V.cwiseAbs().maxCoeff()) / dir.cwiseAbs().maxCoeff();
    auto central = [&](double step) {
      return (objective(fd_solver, z0p, V + step * dir) -
              objective(fd_solver, z0p, V - step * dir)) /
             (2.0 * step);
    };
    const double fd = (4.0 * central(h) - central(2.0 * h)) / 3.0;
    const double adjoint = (g_V.array() * dir.array()).sum();
    const double err = std::abs(adjoint - fd) / std::abs(fd);
    worst = std::max(worst, err);
    std::printf("  dJ/dV . d[%d]  adjoint % .10e  fd % .10e  rel %.2e\n", d, adjoint, fd, err);
    EXPECT_LT(err, 3e-6) << "direction " << d;
  }
  std::printf("worst relative error %.2e\n", worst);
}

TEST(AdjointGradient, MatchesFiniteDifferencesOfTheObjective) { checkGradient({}); }

// The hat integrals of eq. 34 come from differences of two moments read at the nodes; a fine
// mesh makes the intervals short and any cancellation in those differences visible. Smooth
// directions: white noise on 100 nodes puts a kink of random size at every node, and the
// central differences of the adaptive integration through them are off by up to 3e-5 (the
// per-node quadratures this replaced gave the same adjoint values to 1e-9 there).
TEST(AdjointGradient, MatchesFiniteDifferencesOnAFineMesh) {
  GradientCase test;
  test.nodes = 100;
  test.smooth_directions = true;
  checkGradient(test);
}

// The 3D biped on its free base: every component of z0' (the Euler angles, the lateral
// velocity) and smooth control directions, with the torque regularisation of the solver's
// default on.
TEST(AdjointGradient, MatchesFiniteDifferencesOnTheThreeDimensionalBiped) {
  checkGradient({.torque_weight = 1e-4,
                 .smooth_directions = true,
                 .problem = testing::biped12RunningProblem()});
}

TEST(AdjointGradient, MatchesFiniteDifferencesWithTorqueRegularisation) {
  checkGradient({.torque_weight = 1e-2});
}

TEST(AdjointGradient, MatchesFiniteDifferencesForPositiveWork) {
  checkGradient({.cost = CostType::kPositiveWork});
}

TEST(AdjointGradient, MatchesFiniteDifferencesForTorqueSquared) {
  checkGradient({.cost = CostType::kTorqueSquared});
}

PhysicalConstraints allPhysicalConstraints() {
  PhysicalConstraints c;
  c.normal_force = c.friction = c.foot_clearance = c.torque_limits = c.velocity_limits =
      c.joint_limits = true;
  c.friction_coefficient = 0.3;
  return c;
}

// The control amplitude of the physical-constraint tests [rad/s^2]: large enough for every
// condition to be violated somewhere on the step at the test point.
constexpr double kPhysicalAmplitude = 20.0;

// The five-link problem with every actuated joint's URDF limits lowered to 15 N m, 2 rad/s and
// [-0.25, 0.25] rad, so that the test controls and the test point's motion violate them.
GaitProblem lowLimitProblem() {
  auto model = std::make_shared<Model>(*testing::fiveLinkRunner());
  for (Body& body : model->bodies) {
    if (!body.actuated) continue;
    body.limits.effort = 15.0;
    body.limits.velocity = 2.0;
    body.limits.lower = -0.25;
    body.limits.upper = 0.25;
  }
  return makeGaitProblem(model, testing::fiveLinkRunningSpec());
}

// The biped's limits lowered likewise (its friction cone is the circular one).
GaitProblem lowLimitBiped() {
  auto model = std::make_shared<Model>(*testing::biped12());
  for (Body& body : model->bodies) {
    if (!body.actuated) continue;
    body.limits.effort = 8.0;
    body.limits.velocity = 2.0;
    body.limits.lower = -0.2;
    body.limits.upper = 0.2;
  }
  GaitSpec spec = testing::fiveLinkRunningSpec();
  spec.mirror.clear();
  for (const char* joint :
       {"hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"})
    spec.mirror.emplace_back(std::string("left_") + joint, std::string("right_") + joint);
  return makeGaitProblem(model, spec);
}

// Every physical condition is violated somewhere on the step at the test point (on one support
// arc from landing; the two-sided arcs meet states where the normal force is not): each alone
// gives a positive penalty, and the penalty is part of J but not of the running cost.
TEST(AdjointGradient, PhysicalConstraintsAreViolatedAtTheTestPoint) {
  const GaitProblem p = lowLimitProblem();
  const Eigen::VectorXd z0p = testing::runningTestPoint(p);
  const Eigen::MatrixXd V = testControls(p, 10, kPhysicalAmplitude);
  const PhysicalConstraints all = allPhysicalConstraints();
  const char* names[] = {"normal force",  "friction",        "foot clearance",
                         "torque limits", "velocity limits", "joint limits"};
  bool PhysicalConstraints::*flags[] = {
      &PhysicalConstraints::normal_force,    &PhysicalConstraints::friction,
      &PhysicalConstraints::foot_clearance,  &PhysicalConstraints::torque_limits,
      &PhysicalConstraints::velocity_limits, &PhysicalConstraints::joint_limits};
  double sum = 0.0;
  for (int kind = 0; kind < 6; ++kind) {
    AdjointOptions options;
    options.two_sided_support = false;
    options.physical.friction_coefficient = all.friction_coefficient;
    options.physical.*flags[kind] = true;
    AdjointGradient solver(p, 10, options);
    ObjectiveValue value;
    ASSERT_TRUE(solver.evaluate(z0p, V, value).ok);
    std::printf("%-16s penalty %.6g J\n", names[kind], value.physical_penalty);
    EXPECT_GT(value.physical_penalty, 0.0) << names[kind];
    sum += value.physical_penalty;
  }
  AdjointOptions options;
  options.two_sided_support = false;
  options.physical = all;
  AdjointGradient solver(p, 10, options);
  ObjectiveValue value;
  ASSERT_TRUE(solver.evaluate(z0p, V, value).ok);
  std::printf("all              penalty %.6g J\n", value.physical_penalty);
  EXPECT_NEAR(value.physical_penalty, sum, 1e-6 * sum);  // the terms add up
  EXPECT_NEAR(value.objective,
              value.running_cost + value.penalty + value.regularisation + value.physical_penalty,
              1e-12 * std::abs(value.objective));
  ObjectiveValue without;
  AdjointOptions none;
  none.two_sided_support = false;
  AdjointGradient plain(p, 10, none);
  ASSERT_TRUE(plain.evaluate(z0p, V, without).ok);
  EXPECT_EQ(without.physical_penalty, 0.0);
  // The same up to the integration error (the penalty's quadrature changes the steps).
  EXPECT_NEAR(value.running_cost, without.running_cost, 1e-6 * std::abs(without.running_cost));
}

// The gradient check above with every physical condition on, each violated on the step. At the
// test point the take-off term is W |c|^2 = 2.8e4 J against a physical penalty of 4.3e3 J, so a
// second check leaves it out (W = 0), where the penalty's gradient is not hidden by it, and a
// third keeps only the ground-force conditions (18 J of the 8.7e3 J all conditions give on one
// support arc), whose integrand reuses the support dynamics of the costate's linearisation.
//
// The FD step is 1e-4, not 1e-5: the kinks of max(0, g)^2 where a condition starts or stops
// being violated make the integrator's error rougher in the inputs. Measured on dJ/dz0'[8] with
// W = 0 (adjoint 5.01269566, the same to 2e-9 at tolerance 1e-12): FD at h = 1e-3, 1e-4, 1e-5,
// 1e-6 is off by 3e-8, 1.1e-6, 7.5e-6, 4.5e-5 relative, the noise growing as 1 / h.
TEST(AdjointGradient, MatchesFiniteDifferencesWithPhysicalConstraints) {
  checkGradient({.physical = allPhysicalConstraints(),
                 .control_amplitude = kPhysicalAmplitude,
                 .problem = lowLimitProblem()});
}

// The same on the free base: the circular friction cone and every limit of the 3D biped.
TEST(AdjointGradient, MatchesFiniteDifferencesOfThePhysicalPenaltyOnTheThreeDimensionalBiped) {
  checkGradient({.physical = allPhysicalConstraints(),
                 .takeoff_weight = 0.0,
                 .control_amplitude = kPhysicalAmplitude,
                 .smooth_directions = true,
                 .problem = lowLimitBiped()});
}

TEST(AdjointGradient, MatchesFiniteDifferencesOfThePhysicalPenaltyAlone) {
  checkGradient({.physical = allPhysicalConstraints(),
                 .takeoff_weight = 0.0,
                 .control_amplitude = kPhysicalAmplitude,
                 .problem = lowLimitProblem()});
}

// One-sided, where the test point's support arc violates the normal force too (the
// two-sided arcs meet other states there: friction alone is violated on them).
TEST(AdjointGradient, MatchesFiniteDifferencesOfTheGroundForcePenalty) {
  PhysicalConstraints ground;
  ground.normal_force = ground.friction = true;
  ground.friction_coefficient = allPhysicalConstraints().friction_coefficient;
  checkGradient({.physical = ground,
                 .takeoff_weight = 0.0,
                 .control_amplitude = kPhysicalAmplitude,
                 .two_sided = false,
                 .problem = lowLimitProblem()});
}

// The physical penalty belongs with the cost: the take-off Jacobian leaves it out.
TEST(AdjointGradient, TakeoffJacobianLeavesThePhysicalPenaltyOut) {
  const GaitProblem p = lowLimitProblem();
  const int M = 5;
  AdjointOptions options;
  options.rtol = options.atol = options.rtol_adjoint = options.atol_adjoint = 1e-12;
  AdjointGradient plain(p, M, options);
  options.physical = allPhysicalConstraints();
  AdjointGradient physical(p, M, options);
  const Eigen::VectorXd z0p = testing::runningTestPoint(p);
  const Eigen::MatrixXd V = testControls(p, M, kPhysicalAmplitude);
  ObjectiveValue value;
  Eigen::MatrixXd a_z0p, a_V, b_z0p, b_V;
  ASSERT_TRUE(plain.takeoffJacobian(z0p, V, value, a_z0p, a_V).ok);
  ASSERT_TRUE(physical.takeoffJacobian(z0p, V, value, b_z0p, b_V).ok);
  EXPECT_GT(value.physical_penalty, 0.0);
  // Equal up to the integration error (the penalty's quadrature changes the forward steps).
  EXPECT_LT((a_z0p - b_z0p).cwiseAbs().maxCoeff(), 1e-6 * a_z0p.cwiseAbs().maxCoeff());
  EXPECT_LT((a_V - b_V).cwiseAbs().maxCoeff(), 1e-6 * a_V.cwiseAbs().maxCoeff());
}

// Repeated evaluations reuse the CVODES memory and give the same numbers. A solve at another
// point goes before each, so that each integrates afresh (a gradient at the last solved point
// takes that solve's integration: AGradientAtTheLastSolvedPointReusesItsIntegration).
TEST(AdjointGradient, RepeatedEvaluationsAgree) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  AdjointGradient solver(p, 10);
  const Eigen::VectorXd z0p = testing::runningTestPoint(p);
  Eigen::VectorXd other = z0p;
  other(0) += 1e-3;
  const Eigen::MatrixXd V = testControls(p, 10);
  ObjectiveValue a, b, elsewhere;
  Eigen::VectorXd ga, gb;
  Eigen::MatrixXd gVa, gVb;
  ASSERT_TRUE(solver.evaluate(z0p, V, a, ga, gVa).ok);
  ObjectiveValue only;
  ASSERT_TRUE(solver.evaluate(other, V, elsewhere).ok);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(solver.evaluate(z0p, V, only).ok);
  const auto t1 = std::chrono::steady_clock::now();
  ASSERT_TRUE(solver.evaluate(other, V, elsewhere).ok);
  const auto t2 = std::chrono::steady_clock::now();
  ASSERT_TRUE(solver.evaluate(z0p, V, b, gb, gVb).ok);
  const auto t3 = std::chrono::steady_clock::now();
  EXPECT_GT(solver.stats().forward_steps, 0);
  std::printf("reused solver: forward %.2f ms, forward+backward %.2f ms\n",
              1e3 * std::chrono::duration<double>(t1 - t0).count(),
              1e3 * std::chrono::duration<double>(t3 - t2).count());
  EXPECT_EQ(a.objective, only.objective);
  EXPECT_EQ(a.objective, b.objective);
  EXPECT_EQ(ga, gb);
  EXPECT_EQ(gVa, gVb);
  EXPECT_NEAR(a.objective, a.net_work + a.penalty + a.regularisation + a.physical_penalty,
              1e-12 * std::abs(a.objective));
  EXPECT_EQ(a.physical_penalty, 0.0);  // no physical condition by default
}

// A forward solve at another tolerance: at the options' own it is the same solve, bit for bit;
// at 1e-9 (the restoration's coarse stage) c agrees to its global error with fewer steps.
TEST(AdjointGradient, AForwardSolveAtAnotherTolerance) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  AdjointOptions options;
  options.rtol = options.atol = 1e-12;
  AdjointGradient solver(p, 10, options);
  const Eigen::VectorXd z0p = testing::runningTestPoint(p);
  const Eigen::MatrixXd V = testControls(p, 10);
  ObjectiveValue fine, same, coarse;
  ASSERT_TRUE(solver.evaluate(z0p, V, fine).ok);
  const Eigen::VectorXd c_fine = solver.lastTakeoffResidual();
  const long fine_steps = solver.stats().forward_steps;
  ASSERT_TRUE(solver.evaluateAtTolerance(z0p, V, 1e-12, same).ok);
  EXPECT_EQ(same.objective, fine.objective);
  EXPECT_EQ(solver.lastTakeoffResidual(), c_fine);
  ASSERT_TRUE(solver.evaluateAtTolerance(z0p, V, 1e-9, coarse).ok);
  std::printf("forward steps at 1e-12: %ld, at 1e-9: %ld; |c| %.3e, change %.3e\n", fine_steps,
              solver.stats().forward_steps, c_fine.norm(),
              (solver.lastTakeoffResidual() - c_fine).norm());
  EXPECT_LT(solver.stats().forward_steps, fine_steps);
  EXPECT_LT((solver.lastTakeoffResidual() - c_fine).norm(), 1e-5 * c_fine.norm());
  EXPECT_NEAR(coarse.net_work, fine.net_work, 1e-6 * std::abs(fine.net_work));
  EXPECT_FALSE(solver.evaluateAtTolerance(z0p, V, 0.0, coarse).ok);
}

// The cost integrals held at their own, looser tolerance: on the physical problem at the test
// point (every condition violated somewhere, so the penalty's integrand bends) each integral
// keeps its digits to that tolerance against a solve with everything at 1e-12, the state and c
// stay at the state's accuracy, and the solve takes fewer steps.
TEST(AdjointGradient, TheCostIntegralsAtTheirOwnToleranceKeepTheirDigits) {
  const GaitProblem p = lowLimitProblem();
  AdjointOptions options;
  options.rtol = options.atol = 1e-12;
  options.cost.type = CostType::kPositiveWork;
  options.torque_weight = 1e-4;
  options.physical = allPhysicalConstraints();
  AdjointGradient exact(p, 10, options);
  options.integral_tolerance = 1e-9;
  AdjointGradient loose(p, 10, options);
  const Eigen::VectorXd z0p = testing::runningTestPoint(p);
  const Eigen::MatrixXd V = testControls(p, 10, kPhysicalAmplitude);
  ObjectiveValue a, b;
  ASSERT_TRUE(exact.evaluate(z0p, V, a).ok);
  ASSERT_TRUE(loose.evaluate(z0p, V, b).ok);
  std::printf("forward steps %ld (integrals at 1e-12), %ld (at 1e-9); J %.12g and %.12g\n",
              exact.stats().forward_steps, loose.stats().forward_steps, a.objective, b.objective);
  EXPECT_LT(loose.stats().forward_steps, exact.stats().forward_steps);
  // Bound: 2e-7 of the integral and its scale (measured up to 6e-8: the global error of a
  // bending integrand, about 60 local tolerances).
  auto near = [](const char* what, double x, double y, double scale) {
    std::printf("%s: %.12g against %.12g, %.1e relative\n", what, x, y,
                std::abs(x - y) / (std::abs(y) + scale));
    EXPECT_NEAR(x, y, 2e-7 * (std::abs(y) + scale)) << what;
  };
  near("running cost", b.running_cost, a.running_cost, 1.0);
  near("net work", b.net_work, a.net_work, std::abs(a.running_cost));
  near("physical penalty", b.physical_penalty, a.physical_penalty, 1.0);
  near("regularisation", b.regularisation, a.regularisation, 1.0);
  near("objective", b.objective, a.objective, 1.0);
  EXPECT_LT((loose.lastTakeoffResidual() - exact.lastTakeoffResidual()).norm(),
            1e-6 * exact.lastTakeoffResidual().norm());
}

// The solver's costate tolerance (GaitSolverOptions::adjoint_tolerance) against a costate
// solved at 1e-13, with the solver's own options (no take-off penalty: continuity is held by
// the restoration), on both models, with and without the physical penalty: the gradient keeps
// its digits to 1e-6 relative (measured up to 1.4e-7, biped12's physical penalty), in fewer
// backward steps than at 1e-10.
TEST(AdjointGradient, TheSolversCostateToleranceKeepsTheGradientsDigits) {
  struct Case {
    const char* name;
    GaitProblem problem;
    bool physical;
  };
  const Case cases[] = {{"five-link", testing::fiveLinkRunningProblem(), false},
                        {"biped12", testing::biped12RunningProblem(), false},
                        {"five-link, physical", lowLimitProblem(), true},
                        {"biped12, physical", lowLimitBiped(), true}};
  const GaitSolverOptions solver_options;
  for (const Case& test : cases) {
    AdjointOptions options;
    options.penalty_weight = 0.0;
    options.torque_weight = solver_options.torque_weight;
    options.rtol = options.atol = solver_options.integration_tolerance;
    options.integral_tolerance = solver_options.cost_tolerance;
    if (test.physical) {
      options.cost.type = CostType::kPositiveWork;
      options.physical = allPhysicalConstraints();
    }
    const Eigen::VectorXd z0p = testing::runningTestPoint(test.problem);
    const Eigen::MatrixXd V =
        testControls(test.problem, 10, test.physical ? kPhysicalAmplitude : 5.0);
    // The gradient (z0' then V) at a costate tolerance, and the backward steps it took.
    auto gradient = [&](double tolerance, long* backward_steps) {
      AdjointOptions o = options;
      o.rtol_adjoint = o.atol_adjoint = tolerance;
      AdjointGradient solver(test.problem, 10, o);
      ObjectiveValue value;
      Eigen::VectorXd g_z0p;
      Eigen::MatrixXd g_V;
      EXPECT_TRUE(solver.evaluate(z0p, V, value, g_z0p, g_V).ok) << test.name;
      if (backward_steps != nullptr) *backward_steps = solver.stats().backward_steps;
      Eigen::VectorXd g(g_z0p.size() + g_V.size());
      g << g_z0p, g_V.reshaped();
      return g;
    };
    long loose_steps = 0, tight_steps = 0;
    const Eigen::VectorXd exact = gradient(1e-13, nullptr);
    const Eigen::VectorXd loose = gradient(solver_options.adjoint_tolerance, &loose_steps);
    gradient(1e-10, &tight_steps);
    const double error = (loose - exact).norm() / exact.norm();
    std::printf(
        "%-20s costate at %.0e: gradient %.2e relative, %ld backward steps (%ld at 1e-10)\n",
        test.name, solver_options.adjoint_tolerance, error, loose_steps, tight_steps);
    EXPECT_LT(error, 1e-6) << test.name;
    EXPECT_LT(loose_steps, tight_steps) << test.name;
  }
}

// Bad inputs and failing integrations come back as a status with a message, not an exception.
TEST(AdjointGradient, FailuresAreReported) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  EXPECT_THROW(AdjointGradient(p, 1), std::invalid_argument);
  AdjointOptions options;
  options.max_steps = 3;
  AdjointGradient solver(p, 4, options);
  ObjectiveValue value;
  const Eigen::VectorXd z0p = testing::runningTestPoint(p);
  AdjointStatus status = solver.evaluate(z0p, Eigen::MatrixXd::Zero(3, p.nv()), value);
  EXPECT_FALSE(status.ok);
  EXPECT_NE(status.message.find("shape"), std::string::npos) << status.message;
  status = solver.evaluate(z0p, testControls(p, 4), value);
  EXPECT_FALSE(status.ok);
  EXPECT_NE(status.message.find("CV_TOO_MUCH_WORK"), std::string::npos) << status.message;
  EXPECT_EQ(status.message.rfind("support phase: forward solve failed", 0), 0u) << status.message;
  Eigen::VectorXd bad = z0p;
  bad(0) = std::nan("");
  EXPECT_FALSE(solver.evaluate(bad, testControls(p, 4), value).ok);
}

// A gradient asked at the point, and tolerances, of the last forward solve takes that solve's
// integration from the CVODES memories instead of repeating it: the same numbers bit for bit as
// a fresh solver's, with no forward step; at another point, or after a solve at another
// tolerance, it integrates again.
TEST(AdjointGradient, AGradientAtTheLastSolvedPointReusesItsIntegration) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  const int M = 10;
  AdjointGradient reusing(p, M), fresh(p, M);
  const Eigen::VectorXd z0p = testing::runningTestPoint(p);
  Eigen::VectorXd other = z0p;
  other(0) += 1e-3;
  const Eigen::MatrixXd V = testControls(p, M);
  ObjectiveValue value, fresh_value;
  Eigen::VectorXd g, fresh_g;
  Eigen::MatrixXd g_V, fresh_g_V, dc_dz0p, dc_dV, fresh_dc_dz0p, fresh_dc_dV;
  ASSERT_TRUE(fresh.evaluate(z0p, V, fresh_value, fresh_g, fresh_g_V).ok);
  ASSERT_TRUE(fresh.takeoffJacobian(z0p, V, fresh_value, fresh_dc_dz0p, fresh_dc_dV).ok);

  ASSERT_TRUE(reusing.evaluate(z0p, V, value).ok);
  ASSERT_TRUE(reusing.evaluate(z0p, V, value, g, g_V).ok);
  EXPECT_EQ(reusing.stats().forward_steps, 0);
  EXPECT_EQ(g, fresh_g);
  EXPECT_EQ(g_V, fresh_g_V);
  EXPECT_EQ(value.objective, fresh_value.objective);
  ASSERT_TRUE(reusing.takeoffJacobian(z0p, V, value, dc_dz0p, dc_dV).ok);
  EXPECT_EQ(reusing.stats().forward_steps, 0);
  EXPECT_EQ(dc_dz0p, fresh_dc_dz0p);
  EXPECT_EQ(dc_dV, fresh_dc_dV);

  ASSERT_TRUE(reusing.evaluate(other, V, value).ok);
  ASSERT_TRUE(reusing.evaluate(z0p, V, value, g, g_V).ok);
  EXPECT_GT(reusing.stats().forward_steps, 0);
  EXPECT_EQ(g, fresh_g);
  ASSERT_TRUE(reusing.evaluateAtTolerance(z0p, V, 1e-9, value).ok);
  ASSERT_TRUE(reusing.evaluate(z0p, V, value, g, g_V).ok);
  EXPECT_GT(reusing.stats().forward_steps, 0);
  EXPECT_EQ(g, fresh_g);
}

// The gradient and the take-off Jacobian from one backward solve (the minimiser's evaluation at
// a trial point) against each from a solve of its own at the same tolerance (1e-10), on both
// models: the same within 2e-8 of each block's largest entry (measured 1.5e-9 to 4.3e-9; the
// step sequences differ).
TEST(AdjointGradient, TheGradientAndTheJacobianInOneSolveAreThoseOfTheirOwnSolves) {
  for (const GaitProblem& p :
       {testing::fiveLinkRunningProblem(), testing::biped12RunningProblem()}) {
    const int M = 10;
    AdjointOptions options;
    options.jacobian_tolerance = options.rtol_adjoint;
    AdjointGradient solver(p, M, options);
    const Eigen::VectorXd z0p = testing::runningTestPoint(p);
    const Eigen::MatrixXd V = testControls(p, M);
    ObjectiveValue value;
    Eigen::VectorXd g_z0p, own_g_z0p;
    Eigen::MatrixXd g_V, own_g_V, dc_dz0p, dc_dV, own_dc_dz0p, own_dc_dV;
    AdjointStatus status = solver.evaluate(z0p, V, value, g_z0p, g_V, dc_dz0p, dc_dV);
    ASSERT_TRUE(status.ok) << status.message;
    status = solver.evaluate(z0p, V, value, own_g_z0p, own_g_V);
    ASSERT_TRUE(status.ok) << status.message;
    status = solver.takeoffJacobian(z0p, V, value, own_dc_dz0p, own_dc_dV);
    ASSERT_TRUE(status.ok) << status.message;
    const auto error = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
      return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
    };
    const double gradient_error = std::max(error(g_z0p, own_g_z0p), error(g_V, own_g_V));
    const double jacobian_error = std::max(error(dc_dz0p, own_dc_dz0p), error(dc_dV, own_dc_dV));
    std::printf("nq %d: gradient within %.2e, Jacobian within %.2e of their own solves\n", p.nq,
                gradient_error, jacobian_error);
    EXPECT_LT(gradient_error, 2e-8);
    EXPECT_LT(jacobian_error, 2e-8);
  }
}

// The take-off Jacobian (one costate per row of c) against central differences of c: each z0'
// column to 1e-7 of its own largest entry, the control columns to 1e-7 of the largest entry of
// the control block (measured: up to 2.0e-9 and 7.2e-9 of it). Two-sided at M = 2, where the
// support phase's second part is empty, and at M = 5; one-sided (eq. 20's c, the guess's
// restoration's) at M = 5. Before the integrations restarted at the control nodes, the
// quadratures through the kinks left a floor of up to 8.5e-7 absolute under the control columns,
// 1e-5 of the block.
TEST(AdjointGradient, TakeoffJacobianMatchesFiniteDifferences) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  for (const auto& [M, two_sided] : {std::pair{2, true}, std::pair{5, true}, std::pair{5, false}}) {
    AdjointOptions options;
    options.two_sided_support = two_sided;
    options.rtol = options.atol = options.rtol_adjoint = options.atol_adjoint = 1e-12;
    AdjointGradient adjoint(p, M, options);
    const Eigen::VectorXd z0p = testing::runningTestPoint(p);
    const Eigen::MatrixXd V = testControls(p, M);
    ObjectiveValue value;
    Eigen::MatrixXd dc_dz0p, dc_dV;
    const AdjointStatus status = adjoint.takeoffJacobian(z0p, V, value, dc_dz0p, dc_dV);
    ASSERT_TRUE(status.ok) << status.message;
    ASSERT_EQ(dc_dz0p.rows(), 2 * p.nq);
    ASSERT_EQ(dc_dV.cols(), M * p.nv());
    auto residual = [&](const Eigen::VectorXd& zz, const Eigen::MatrixXd& VV) {
      ObjectiveValue v;
      EXPECT_TRUE(adjoint.evaluate(zz, VV, v).ok);
      return Eigen::VectorXd(adjoint.lastTakeoffResidual());
    };
    // Richardson's extrapolation of central differences at h and 2h: truncation O(h^4), so that
    // h is large enough for the adaptive integrator's noise (1e-12 |c| / h) to stay below 1e-8.
    const double h = 1e-3;
    auto derivative = [&](const auto& shifted) {
      auto central = [&](double step) {
        return Eigen::VectorXd((shifted(step) - shifted(-step)) / (2.0 * step));
      };
      return Eigen::VectorXd((4.0 * central(h) - central(2.0 * h)) / 3.0);
    };
    double worst_state = 0.0, worst_control = 0.0;
    for (int i = 0; i < p.nz0(); ++i) {
      const Eigen::VectorXd fd = derivative([&](double step) {
        Eigen::VectorXd z = z0p;
        z(i) += step;
        return residual(z, V);
      });
      const double error = (dc_dz0p.col(i) - fd).cwiseAbs().maxCoeff() / fd.cwiseAbs().maxCoeff();
      worst_state = std::max(worst_state, error);
      EXPECT_LT(error, 1e-7) << "z0' entry " << i;
    }
    const double control_scale = dc_dV.cwiseAbs().maxCoeff();
    for (int i = 0; i < M * p.nv(); i += 3) {
      const Eigen::VectorXd fd = derivative([&](double step) {
        Eigen::MatrixXd W = V;
        W.data()[i] += step;
        return residual(z0p, W);
      });
      const double error = (dc_dV.col(i) - fd).cwiseAbs().maxCoeff();
      worst_control = std::max(worst_control, error);
      EXPECT_LT(error, 1e-7 * control_scale) << "control entry " << i;
    }
    std::printf(
        "M = %d: worst z0' column error %.2e (relative), control column error %.2e (absolute; "
        "block's largest entry %.3g)\n",
        M, worst_state, worst_control, control_scale);
  }
}

// Runs the flight phase on a thread of the test's own, as a caller with a free core would.
class TwoThreads final : public PhaseExecutor {
 public:
  void runBoth(PhaseTask& task) override {
    std::thread flight([&] { task.run(1); });
    task.run(0);
    flight.join();
    ++calls;
  }
  int calls = 0;
};

// The parts integrated apart are the Bolza problem's arcs: a classical Runge-Kutta integration
// of each (bolzaDynamics of its phase, 256 steps per control interval so that no step straddles
// a node) gives the same take-off state, continuity residual and net work, on one thread and on
// two. Two-sided: the flight phase from landing, the support phase from landing to tau_m and
// from the flight phase's end (its support coordinates) back to tau_m, c their mismatch there
// with the base rows of eq. 20 at take-off. One-sided: the support phase from landing to
// take-off, c eq. 20's. Measured: states within 8e-12, c within 9e-12, net work within 3e-11
// (five-link) and 3e-10 (biped12).
TEST(AdjointGradient, ThePartsIntegratedApartAreTheBolzaProblemsArcs) {
  for (const GaitProblem& p :
       {testing::fiveLinkRunningProblem(), testing::biped12RunningProblem()}) {
    SCOPED_TRACE(p.model->name);
    const int M = 7;
    const double tau_m = 4.0 / 6.0;  // the meeting node at M = 7
    const Eigen::VectorXd z0p = testing::runningTestPoint(p);
    const Eigen::MatrixXd V = testControls(p, M, 2.0);
    const int ns = p.ns, nq = p.nq;

    ProblemWorkspace ws(p);
    Eigen::VectorXd z0(p.nz);
    ASSERT_TRUE(landingState(p, ws, z0p, z0, nullptr));
    const int n = p.nz + 1;  // z and the phase's net work
    // z from tau0 to tau1 (either way) under one phase's dynamics; returns its net work.
    auto integrate = [&](Eigen::VectorXd& z, double tau0, double tau1, Phases phase) {
      auto rhs = [&](double tau, const Eigen::VectorXd& y, Eigen::VectorXd& dy) {
        Eigen::VectorXd v(p.nv());
        interpolateControls(V, tau, v);
        EXPECT_TRUE(bolzaDynamics(p, ws, y.head(p.nz), v, dy.head(p.nz), nullptr, nullptr, phase));
        dy(p.nz) = netWorkIntegrand(p, ws, y.head(p.nz), nullptr, nullptr, phase);
      };
      Eigen::VectorXd y = Eigen::VectorXd::Zero(n), k1(n), k2(n), k3(n), k4(n);
      y.head(p.nz) = z;
      const int steps = static_cast<int>(std::lround(256 * (M - 1) * std::abs(tau1 - tau0)));
      const double h = (tau1 - tau0) / steps;
      for (int i = 0; i < steps; ++i) {
        const double t = tau0 + i * h;
        rhs(t, y, k1);
        rhs(t + 0.5 * h, y + 0.5 * h * k1, k2);
        rhs(t + 0.5 * h, y + 0.5 * h * k2, k3);
        rhs(t + h, y + h * k3, k4);
        y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      }
      z = y.head(p.nz);
      return tau1 > tau0 ? y(p.nz) : -y(p.nz);  // the integral over tau either way
    };
    Eigen::VectorXd flight_end = z0;
    const double flight_work = integrate(flight_end, 0.0, 1.0, Phases::kFlight);

    TwoThreads threads;
    for (const bool two_sided : {true, false}) {
      SCOPED_TRACE(two_sided ? "two-sided" : "one-sided");
      // The take-off state's support coordinates: the flight phase's end's, or the support
      // phase's end.
      Eigen::VectorXd takeoff = flight_end;
      takeoff.segment(p.xs(), ns) = flight_end.segment(p.xf(), ns);
      takeoff.segment(p.xsd(), ns) = flight_end.segment(p.xfd(), ns);
      Eigen::VectorXd early = z0, late = takeoff;
      double work = flight_work;
      work += integrate(early, 0.0, two_sided ? tau_m : 1.0, Phases::kSupport);
      if (two_sided) {
        work += integrate(late, 1.0, tau_m, Phases::kSupport);
      } else {
        takeoff.head(2 * ns) = early.head(2 * ns);
      }
      Eigen::VectorXd c(2 * nq);
      takeoffResidual(p, ws, takeoff, c, nullptr);
      c.head(ns) = early.segment(p.xs(), ns) - late.segment(p.xs(), ns);
      c.segment(nq, ns) = early.segment(p.xsd(), ns) - late.segment(p.xsd(), ns);
      for (PhaseExecutor* executor :
           {static_cast<PhaseExecutor*>(nullptr), static_cast<PhaseExecutor*>(&threads)}) {
        SCOPED_TRACE(executor == nullptr ? "one thread" : "two threads");
        AdjointOptions options;
        options.rtol = options.atol = 1e-13;
        options.two_sided_support = two_sided;
        options.phase_executor = executor;
        AdjointGradient adjoint(p, M, options);
        ObjectiveValue value;
        ASSERT_TRUE(adjoint.evaluate(z0p, V, value).ok);
        const Eigen::VectorXd& z1 = adjoint.finalState();
        const double scale = 1.0 + takeoff.cwiseAbs().maxCoeff();
        const double state_error = (z1 - takeoff).cwiseAbs().maxCoeff();
        const double c_error = (adjoint.lastTakeoffResidual() - c).cwiseAbs().maxCoeff();
        std::printf("%s, %s: take-off state within %.1e, c within %.1e, net work within %.1e\n",
                    p.model->name.c_str(), two_sided ? "two-sided" : "one-sided", state_error,
                    c_error, std::abs(value.net_work - work));
        EXPECT_LT(state_error, 1e-9 * scale);
        EXPECT_LT(c_error, 1e-9 * scale);
        EXPECT_NEAR(value.net_work, work, 1e-8 * (1.0 + std::abs(work)));
        EXPECT_EQ(z1(p.alpha()), z0(p.alpha()));  // constant (eq. 16)
      }
    }
  }
}

// An evaluation with everything it gives: the objective, its gradient and the take-off
// Jacobian.
struct FullEvaluation {
  ObjectiveValue value;
  Eigen::VectorXd grad_z0p;
  Eigen::MatrixXd grad_V, dc_dz0p, dc_dV;
};

FullEvaluation evaluateFully(AdjointGradient& adjoint, const Eigen::VectorXd& z0p,
                             const Eigen::MatrixXd& V) {
  FullEvaluation e;
  EXPECT_TRUE(adjoint.evaluate(z0p, V, e.value, e.grad_z0p, e.grad_V, e.dc_dz0p, e.dc_dV).ok);
  return e;
}

void expectTheSameBits(const FullEvaluation& a, const FullEvaluation& b) {
  EXPECT_EQ(a.value.objective, b.value.objective);
  EXPECT_EQ(a.value.net_work, b.value.net_work);
  EXPECT_EQ(a.grad_z0p, b.grad_z0p);
  EXPECT_EQ(a.grad_V, b.grad_V);
  EXPECT_EQ(a.dc_dz0p, b.dc_dz0p);
  EXPECT_EQ(a.dc_dV, b.dc_dV);
}

// Two threads give the numbers of one, bit for bit: the phases share only read-only inputs
// and their sums are taken in a fixed order.
TEST(AdjointGradient, TwoThreadsGiveTheNumbersOfOneBitForBit) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  const int M = 8;
  TwoThreads threads;
  AdjointOptions options;
  options.phase_executor = &threads;
  AdjointGradient two(p, M, options);
  AdjointGradient one(p, M);
  const Eigen::VectorXd z0p = testing::runningTestPoint(p);
  const Eigen::MatrixXd V = testControls(p, M);
  const FullEvaluation a = evaluateFully(one, z0p, V);
  const FullEvaluation b = evaluateFully(two, z0p, V);
  EXPECT_EQ(threads.calls, 2);  // the forward and the backward solve
  expectTheSameBits(a, b);
  EXPECT_EQ(one.lastTakeoffResidual(), two.lastTakeoffResidual());
  EXPECT_EQ(one.stats().forward_steps, two.stats().forward_steps);
}

// A forward solution store too small for a node interval's solve grows, and that interval is
// solved again: the numbers are those of a store that held the whole solution from the start,
// before the growth and after it (in which the store's backward problems are made anew).
TEST(AdjointGradient, AStoreTooSmallForTheForwardSolutionChangesNoNumber) {
  for (const GaitProblem& p :
       {testing::fiveLinkRunningProblem(), testing::biped12RunningProblem()}) {
    const int M = 6;
    AdjointOptions small;
    small.checkpoint_steps = 3;
    AdjointGradient grown(p, M, small);
    AdjointGradient whole(p, M);
    const Eigen::VectorXd z0p = testing::runningTestPoint(p);
    for (int call = 0; call < 3; ++call) {
      const Eigen::MatrixXd V = testControls(p, M, call == 1 ? 2.0 : 5.0);
      expectTheSameBits(evaluateFully(whole, z0p, V), evaluateFully(grown, z0p, V));
      EXPECT_EQ(whole.stats().backward_steps, grown.stats().backward_steps);
      // The first solve ran again wherever the store grew; the third, a repeat of the first's
      // controls, fits in what the stores have become.
      if (call == 0) {
        EXPECT_GT(grown.stats().forward_steps, whole.stats().forward_steps);
      } else if (call == 2) {
        EXPECT_EQ(grown.stats().forward_steps, whole.stats().forward_steps);
      }
    }
  }
}

// Where the stores may not grow, the backward solve recomputes the forward solution between
// checkpoints: the same forward solve, a gradient that differs within the costate's tolerance.
TEST(AdjointGradient, StoresAtTheirBoundRecomputeBetweenCheckpoints) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  const int M = 6;
  AdjointOptions bounded;
  bounded.checkpoint_steps = 3;
  bounded.max_stored_steps = 3 * (M - 1);  // what the first stores take
  AdjointGradient recomputing(p, M, bounded);
  AdjointGradient whole(p, M);
  const Eigen::VectorXd z0p = testing::runningTestPoint(p);
  const Eigen::MatrixXd V = testControls(p, M);
  ObjectiveValue a, b;
  Eigen::VectorXd ga, gb;
  Eigen::MatrixXd gVa, gVb;
  ASSERT_TRUE(whole.evaluate(z0p, V, a, ga, gVa).ok);
  ASSERT_TRUE(recomputing.evaluate(z0p, V, b, gb, gVb).ok);
  EXPECT_EQ(a.objective, b.objective);
  EXPECT_EQ(whole.stats().forward_steps, recomputing.stats().forward_steps);
  EXPECT_NE(whole.stats().backward_steps, recomputing.stats().backward_steps);
  EXPECT_LT((ga - gb).norm(), 1e-6 * ga.norm());
  EXPECT_LT((gVa - gVb).norm(), 1e-6 * gVa.norm());
}

// A raised cancel flag stops the integration in progress and is reported as such.
TEST(AdjointGradient, CancelFlagStopsTheIntegration) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  std::atomic<bool> cancel{true};
  AdjointOptions options;
  options.cancel = &cancel;
  AdjointGradient adjoint(p, 4, options);
  ObjectiveValue value;
  const AdjointStatus status =
      adjoint.evaluate(testing::runningTestPoint(p), Eigen::MatrixXd::Zero(4, p.nv()), value);
  EXPECT_FALSE(status.ok);
  EXPECT_TRUE(status.cancelled);
  cancel = false;
  EXPECT_TRUE(
      adjoint.evaluate(testing::runningTestPoint(p), Eigen::MatrixXd::Zero(4, p.nv()), value).ok);
  // On two threads, both phases stop and the cancellation is what is reported.
  TwoThreads threads;
  options.phase_executor = &threads;
  AdjointGradient threaded(p, 4, options);
  cancel = true;
  const AdjointStatus both =
      threaded.evaluate(testing::runningTestPoint(p), Eigen::MatrixXd::Zero(4, p.nv()), value);
  EXPECT_FALSE(both.ok);
  EXPECT_TRUE(both.cancelled);
  EXPECT_EQ(both.message, "cancelled");
}

}  // namespace
}  // namespace gaitopt
