#include "core/problem/physical_penalty.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "core/dynamics/support_dynamics.hpp"
#include "core/problem/bolza_dynamics.hpp"
#include "core/problem/problem_workspace.hpp"
#include "tests/support/finite_difference.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

using testing::centralDifference;
using testing::relativeError;

// The five-link runner's coordinates: theta = (left hip, left knee, right hip, right knee),
// pitch, base x, base z; the stance foot is the left one. Its URDF limits: 150 N m, 20 rad/s.

// A state that violates every condition in both phases: in support the stance (left) knee is
// bent and the swing leg straight, so the swing foot is below the ground, the rates exceed
// 20 rad/s and the torques 150 N m, and the ground pulls the foot down and back (fz < 0,
// |fx| > mu |fz|); in flight the base is 0.4 m high on 0.6 m legs, with rates and torques over
// the limits again.
Eigen::VectorXd violatingState(const GaitProblem& p) {
  Eigen::VectorXd z(p.nz);
  z.segment(p.xs(), p.ns) << 0.3, 1.2, -0.2, 0.05, 0.1;
  z.segment(p.xsd(), p.ns) << 25.0, -3.0, 2.0, -24.0, 1.0;
  z.segment(p.xf(), p.nq) << 0.4, 0.3, -0.4, 0.3, 0.05, 0.1, 0.4;
  z.segment(p.xfd(), p.nq) << -22.0, 3.0, 21.0, -1.0, 0.5, 1.0, -0.5;
  z(p.alpha()) = 0.4;
  return z;
}

Eigen::VectorXd violatingControls(const GaitProblem& p) {
  Eigen::VectorXd v(p.nv());
  v << 200.0, 300.0, 50.0, 10.0,   // support
      -170.0, 30.0, 160.0, -20.0;  // flight
  return v;
}

// A state that violates nothing: standing still on the straight stance leg with the swing knee
// bent, no torques; in flight 2 m high.
Eigen::VectorXd validState(const GaitProblem& p) {
  Eigen::VectorXd z = Eigen::VectorXd::Zero(p.nz);
  z.segment(p.xs(), p.ns) << 0.0, 0.0, -0.3, 1.0, 0.0;
  z.segment(p.xf(), p.nq) << 0.2, 0.4, -0.2, 0.4, 0.0, 0.3, 2.0;
  z.segment(p.xfd(), p.nq) << 1.0, -1.0, 1.0, -1.0, 0.2, 1.0, -0.5;
  z(p.alpha()) = 0.4;
  return z;
}

PhysicalConstraints allOn() {
  PhysicalConstraints c;
  c.normal_force = c.friction = c.foot_clearance = c.torque_limits = c.velocity_limits = true;
  c.friction_coefficient = 0.5;
  return c;
}

double penalty(PhysicalPenalty& penalty, ProblemWorkspace& ws, const Eigen::VectorXd& z,
               const Eigen::VectorXd& v, Eigen::VectorXd* dz = nullptr,
               Eigen::VectorXd* dv = nullptr) {
  double value = 0.0;
  EXPECT_TRUE(penalty.integrand(ws, z, v, false, value, dz, dv));
  return value;
}

enum class Kind { kNormalForce, kFriction, kFootClearance, kTorqueLimits, kVelocityLimits, kAll };

PhysicalConstraints only(Kind kind) {
  if (kind == Kind::kAll) return allOn();
  PhysicalConstraints c;
  c.friction_coefficient = 0.5;
  c.normal_force = kind == Kind::kNormalForce;
  c.friction = kind == Kind::kFriction;
  c.foot_clearance = kind == Kind::kFootClearance;
  c.torque_limits = kind == Kind::kTorqueLimits;
  c.velocity_limits = kind == Kind::kVelocityLimits;
  return c;
}

// The integrand's gradients w.r.t. z (alpha included) and v against central differences.
void expectExactGradients(PhysicalPenalty& physical, ProblemWorkspace& ws, const Eigen::VectorXd& z,
                          const Eigen::VectorXd& v) {
  Eigen::VectorXd dz(z.size()), dv(v.size());
  const double value = penalty(physical, ws, z, v, &dz, &dv);
  const Eigen::MatrixXd fd_z = centralDifference(
      [&](const Eigen::VectorXd& zz) {
        return Eigen::VectorXd::Constant(1, penalty(physical, ws, zz, v));
      },
      z);
  const Eigen::MatrixXd fd_v = centralDifference(
      [&](const Eigen::VectorXd& vv) {
        return Eigen::VectorXd::Constant(1, penalty(physical, ws, z, vv));
      },
      v);
  const double err_z = relativeError(dz.transpose(), fd_z);
  const double err_v = relativeError(dv.transpose(), fd_v);
  std::printf(
      "integrand %.9g J per unit tau; |dP/dz| %.3e rel err %.2e; |dP/dv| %.3e rel err %.2e\n",
      value, fd_z.cwiseAbs().maxCoeff(), err_z, fd_v.cwiseAbs().maxCoeff(), err_v);
  EXPECT_GT(value, 0.0);
  EXPECT_LT(err_z, 1e-6);
  EXPECT_LT(err_v, 1e-6);
}

class PhysicalPenaltyKind : public ::testing::TestWithParam<Kind> {};

// Each kind alone and all together, at a state where the kind's violations are active in
// every phase it applies to.
TEST_P(PhysicalPenaltyKind, GradientsMatchFiniteDifferences) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  ProblemWorkspace ws(p);
  PhysicalPenalty physical(p, only(GetParam()));
  const Eigen::VectorXd z = violatingState(p);
  const Eigen::VectorXd v = violatingControls(p);

  // Active in each phase: alpha = 1 leaves the support phase alone, alpha = 0 the flight phase.
  const bool support_only = GetParam() == Kind::kNormalForce || GetParam() == Kind::kFriction;
  Eigen::VectorXd z_phase = z;
  z_phase(p.alpha()) = 1.0;
  EXPECT_GT(penalty(physical, ws, z_phase, v), 0.0) << "support phase";
  z_phase(p.alpha()) = 0.0;
  if (support_only)
    EXPECT_EQ(penalty(physical, ws, z_phase, v), 0.0) << "flight phase";
  else
    EXPECT_GT(penalty(physical, ws, z_phase, v), 0.0) << "flight phase";
  expectExactGradients(physical, ws, z, v);
}

// Friction where the foot is pressed down (fz > 0) but slides: |fx| > mu fz, the normal-force
// condition holding.
TEST(PhysicalPenalty, FrictionGradientsMatchFiniteDifferencesWithTheFootPressedDown) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  ProblemWorkspace ws(p);
  Eigen::VectorXd z = violatingState(p);
  z.segment(p.xsd(), p.ns).setZero();
  Eigen::VectorXd v = Eigen::VectorXd::Zero(p.nv());
  v(0) = 300.0;  // the stance hip
  const int na = p.model->n_actuated;
  ASSERT_TRUE(supportForwardDynamics(*p.model, ws.dynamics, p.stance, z.segment(p.xs(), p.ns),
                                     z.segment(p.xsd(), p.ns), v.head(na), ws.support));
  const double fx = ws.support.grf(0), fz = ws.support.grf(1);
  std::printf("grf = (%.3f, %.3f) N\n", fx, fz);
  ASSERT_GT(fz, 0.0);
  ASSERT_GT(std::abs(fx), 0.5 * fz);
  PhysicalPenalty friction(p, only(Kind::kFriction));
  expectExactGradients(friction, ws, z, v);
  PhysicalPenalty normal(p, only(Kind::kNormalForce));
  EXPECT_EQ(penalty(normal, ws, z, v), 0.0);
}

std::string kindName(const ::testing::TestParamInfo<Kind>& info) {
  static const char* const names[] = {"NormalForce",  "Friction",       "FootClearance",
                                      "TorqueLimits", "VelocityLimits", "All"};
  return names[static_cast<int>(info.param)];
}

INSTANTIATE_TEST_SUITE_P(EachKind, PhysicalPenaltyKind,
                         ::testing::Values(Kind::kNormalForce, Kind::kFriction,
                                           Kind::kFootClearance, Kind::kTorqueLimits,
                                           Kind::kVelocityLimits, Kind::kAll),
                         kindName);

TEST(PhysicalPenalty, ZeroWhenEveryConditionIsOff) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  ProblemWorkspace ws(p);
  PhysicalPenalty physical(p, PhysicalConstraints{});
  EXPECT_FALSE(physical.active());
  Eigen::VectorXd dz = Eigen::VectorXd::Ones(p.nz), dv = Eigen::VectorXd::Ones(p.nv());
  EXPECT_EQ(penalty(physical, ws, violatingState(p), violatingControls(p), &dz, &dv), 0.0);
  EXPECT_EQ(dz.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(dv.cwiseAbs().maxCoeff(), 0.0);
}

TEST(PhysicalPenalty, ZeroWhenNothingIsViolated) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  ProblemWorkspace ws(p);
  PhysicalPenalty physical(p, allOn());
  const Eigen::VectorXd z = validState(p);
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(p.nv());
  Eigen::VectorXd dz(p.nz), dv(p.nv());
  EXPECT_EQ(penalty(physical, ws, z, v, &dz, &dv), 0.0);
  EXPECT_EQ(dz.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(dv.cwiseAbs().maxCoeff(), 0.0);
  // The state is valid with a margin, not by accident of a zero weight.
  ASSERT_TRUE(supportForwardDynamics(*p.model, ws.dynamics, p.stance, z.segment(p.xs(), p.ns),
                                     z.segment(p.xsd(), p.ns), v.head(p.model->n_actuated),
                                     ws.support));
  std::printf("valid state: grf = (%.3f, %.3f) N\n", ws.support.grf(0), ws.support.grf(1));
  EXPECT_GT(ws.support.grf(1), 0.1 * physical.forceScale());
  EXPECT_LT(std::abs(ws.support.grf(0)), 0.5 * ws.support.grf(1));
}

// The definition on one violated torque bound: P = weight alpha T (n / e - 1)^2 per unit tau.
TEST(PhysicalPenalty, MatchesItsDefinitionOnOneTorqueBound) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  ProblemWorkspace ws(p);
  PhysicalConstraints c;
  c.torque_limits = true;
  c.weight = 7.0;
  PhysicalPenalty physical(p, c);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(p.nv());
  v(1) = -180.0;  // support, left knee; its effort limit is 150 N m
  const Eigen::VectorXd z = validState(p);
  const double expected = 7.0 * 0.4 * p.period * (180.0 / 150.0 - 1.0) * (180.0 / 150.0 - 1.0);
  EXPECT_NEAR(penalty(physical, ws, z, v), expected, 1e-12 * expected);
  EXPECT_NEAR(physical.forceScale(), 60.0 * 9.81, 1e-9);
  EXPECT_NEAR(physical.heightScale(), 0.6, 1e-12);
}

// The margin tightens a bound: a torque 5 % inside its limit is violated by 5 % at a 10 %
// margin, and the gradient stays exact.
TEST(PhysicalPenalty, MarginTightensTheBounds) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  ProblemWorkspace ws(p);
  PhysicalConstraints c;
  c.torque_limits = true;
  c.weight = 7.0;
  Eigen::VectorXd v = Eigen::VectorXd::Zero(p.nv());
  v(1) = -142.5;  // support, left knee: 0.95 of its effort limit of 150 N m
  const Eigen::VectorXd z = validState(p);
  PhysicalPenalty without(p, c);
  EXPECT_EQ(penalty(without, ws, z, v), 0.0);
  c.margin = 0.1;
  PhysicalPenalty with(p, c);
  const double expected = 7.0 * 0.4 * p.period * 0.05 * 0.05;
  Eigen::VectorXd dz(p.nz), dv(p.nv());
  EXPECT_NEAR(penalty(with, ws, z, v, &dz, &dv), expected, 1e-12);
  // d/dn of 7 alpha T (-n / 150 - 1 + 0.1)^2 at n = -142.5.
  EXPECT_NEAR(dv(1), 2.0 * 7.0 * 0.4 * p.period * 0.05 * (-1.0 / 150.0), 1e-12);
}

// With the support dynamics of bolzaDynamics in the workspace the integrand reuses them and
// gives the same numbers as when it computes them itself.
TEST(PhysicalPenalty, ReusesTheSupportDynamicsOfBolzaDynamics) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  ProblemWorkspace ws(p);
  PhysicalPenalty physical(p, allOn());
  const Eigen::VectorXd z = violatingState(p);
  const Eigen::VectorXd v = violatingControls(p);
  Eigen::VectorXd dz_own(p.nz), dv_own(p.nv()), dz_reused(p.nz), dv_reused(p.nv());
  const double own = penalty(physical, ws, z, v, &dz_own, &dv_own);
  Eigen::VectorXd f(p.nz);
  Eigen::MatrixXd A(p.nz, p.nz), B(p.nz, p.nv());
  ASSERT_TRUE(bolzaDynamics(p, ws, z, v, f, &A, &B));
  double reused = 0.0;
  ASSERT_TRUE(physical.integrand(ws, z, v, true, reused, &dz_reused, &dv_reused));
  EXPECT_EQ(own, reused);
  EXPECT_EQ(dz_own, dz_reused);
  EXPECT_EQ(dv_own, dv_reused);
}

}  // namespace
}  // namespace gaitopt
