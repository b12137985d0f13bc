#include "core/problem/physical_penalty.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "core/dynamics/support_dynamics.hpp"
#include "core/problem/bolza_dynamics.hpp"
#include "core/problem/problem_workspace.hpp"
#include "core/problem/running_cost.hpp"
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
// 20 rad/s, the right knee is bent backwards past its lower limit of 0, and with the controls
// below the torques exceed 150 N m and the ground pulls the foot down and back (fz < 0,
// |fx| > mu |fz|); in flight the base is 0.4 m high on 0.6 m legs, with rates, knee angles and
// torques over the limits again.
Eigen::VectorXd violatingState(const GaitProblem& p) {
  Eigen::VectorXd z(p.nz);
  z.segment(p.xs(), p.ns) << 0.3, 1.2, -0.2, -0.05, 0.1;
  z.segment(p.xsd(), p.ns) << 25.0, -3.0, 2.0, -24.0, 1.0;
  z.segment(p.xf(), p.nq) << 0.4, -0.3, -0.4, 0.3, 0.05, 0.1, 0.4;
  z.segment(p.xfd(), p.nq) << -22.0, 3.0, 21.0, -1.0, 0.5, 1.0, -0.5;
  z(p.alpha()) = 0.4;
  return z;
}

// Joint accelerations [rad/s^2] whose torques exceed the limits in both phases.
Eigen::VectorXd violatingControls(const GaitProblem& p) {
  Eigen::VectorXd v(p.nv());
  v << 400.0, 600.0, 100.0, 20.0,   // support
      -700.0, 100.0, 600.0, -80.0;  // flight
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
  c.normal_force = c.friction = c.foot_clearance = c.torque_limits = c.velocity_limits =
      c.joint_limits = true;
  c.friction_coefficient = 0.5;
  return c;
}

// The integrand at (z, v): the phases' hybrid dynamics first, as the adjoint computes them.
double penalty(PhysicalPenalty& penalty, ProblemWorkspace& ws, const Eigen::VectorXd& z,
               const Eigen::VectorXd& v, Eigen::VectorXd* dz = nullptr,
               Eigen::VectorXd* dv = nullptr) {
  double value = 0.0;
  EXPECT_TRUE(phaseDynamics(penalty.problem(), ws, z, v, dz != nullptr || dv != nullptr));
  EXPECT_TRUE(penalty.integrand(ws, z, value, dz, dv));
  return value;
}

enum class Kind {
  kNormalForce,
  kFriction,
  kFootClearance,
  kTorqueLimits,
  kVelocityLimits,
  kJointLimits,
  kAll
};

PhysicalConstraints only(Kind kind) {
  if (kind == Kind::kAll) return allOn();
  PhysicalConstraints c;
  c.friction_coefficient = 0.5;
  c.normal_force = kind == Kind::kNormalForce;
  c.friction = kind == Kind::kFriction;
  c.foot_clearance = kind == Kind::kFootClearance;
  c.torque_limits = kind == Kind::kTorqueLimits;
  c.velocity_limits = kind == Kind::kVelocityLimits;
  c.joint_limits = kind == Kind::kJointLimits;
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

// Friction where the foot is pressed down (fz > 0) but slides: |f_t| > mu fz, the normal-force
// condition holding; on the planar base (|fx|, two one-sided terms) and on the free base (the
// circular cone).
TEST(PhysicalPenalty, FrictionGradientsMatchFiniteDifferencesWithTheFootPressedDown) {
  for (const GaitProblem& p :
       {testing::fiveLinkRunningProblem(), testing::biped12RunningProblem()}) {
    SCOPED_TRACE(p.model->name);
    ProblemWorkspace ws(p);
    const int na = p.model->n_actuated;
    const int rz = p.model->contact_dim() - 1;
    Eigen::VectorXd z = Eigen::VectorXd::Zero(p.nz);
    z.segment(p.xs(), na) = Eigen::VectorXd::LinSpaced(na, 0.3, -0.2);
    z(p.alpha()) = 0.4;
    // The stance hip's swing acceleration that makes the foot slide, the first that does.
    Eigen::VectorXd v = Eigen::VectorXd::Zero(p.nv());
    bool sliding = false;
    for (int k = 1; k <= 40 && !sliding; ++k) {
      v.head(na).setConstant(k % 2 == 1 ? 25.0 * k : -25.0 * k);
      ASSERT_TRUE(phaseDynamics(p, ws, z, v, false));
      const double fz = ws.support.grf(rz);
      sliding = fz > 0.0 && ws.support.grf.head(rz).norm() > 0.6 * fz;
    }
    ASSERT_TRUE(sliding);
    std::printf("grf = (%s) N\n",
                [&] {
                  std::string out;
                  for (int r = 0; r <= rz; ++r)
                    out += (r ? ", " : "") + std::to_string(ws.support.grf(r));
                  return out;
                }()
                    .c_str());
    PhysicalPenalty friction(p, only(Kind::kFriction));
    expectExactGradients(friction, ws, z, v);
    PhysicalPenalty normal(p, only(Kind::kNormalForce));
    EXPECT_EQ(penalty(normal, ws, z, v), 0.0);
  }
}

std::string kindName(const ::testing::TestParamInfo<Kind>& info) {
  static const char* const names[] = {"NormalForce",  "Friction",       "FootClearance",
                                      "TorqueLimits", "VelocityLimits", "JointLimits",
                                      "All"};
  return names[static_cast<int>(info.param)];
}

INSTANTIATE_TEST_SUITE_P(EachKind, PhysicalPenaltyKind,
                         ::testing::Values(Kind::kNormalForce, Kind::kFriction,
                                           Kind::kFootClearance, Kind::kTorqueLimits,
                                           Kind::kVelocityLimits, Kind::kJointLimits, Kind::kAll),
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
  ASSERT_TRUE(phaseDynamics(p, ws, z, v, false));
  std::printf("valid state: grf = (%.3f, %.3f) N\n", ws.support.grf(0), ws.support.grf(1));
  EXPECT_GT(ws.support.grf(1), 0.1 * physical.forceScale());
  EXPECT_LT(std::abs(ws.support.grf(0)), 0.5 * ws.support.grf(1));
}

// The definition on the torque bounds, from the hybrid dynamics' torques themselves:
// P = weight (alpha T sum_j max(0, |n_s,j| / e - 1)^2 + (1 - alpha) T sum_j ... n_f,j ...).
TEST(PhysicalPenalty, MatchesItsDefinitionOnTheTorqueBounds) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  ProblemWorkspace ws(p);
  PhysicalConstraints c;
  c.torque_limits = true;
  c.weight = 7.0;
  PhysicalPenalty physical(p, c);
  const Eigen::VectorXd z = validState(p);
  const Eigen::VectorXd v = violatingControls(p);
  const double value = penalty(physical, ws, z, v);
  const double alpha = z(p.alpha());
  double expected = 0.0;
  int violated = 0;
  for (int j = 0; j < p.model->n_actuated; ++j) {
    for (const auto& [n, weight] : {std::pair{ws.support.n(j), alpha * p.period},
                                    std::pair{ws.flight.n(j), (1 - alpha) * p.period}}) {
      const double g = std::abs(n) / 150.0 - 1.0;
      if (g > 0.0) expected += 7.0 * weight * g * g, ++violated;
    }
  }
  EXPECT_GT(violated, 0);
  EXPECT_NEAR(value, expected, 1e-12 * expected);
  EXPECT_NEAR(physical.forceScale(), 60.0 * 9.81, 1e-9);
  EXPECT_NEAR(physical.heightScale(), 0.6, 1e-12);
}

// The definition on a joint position bound: P = weight alpha T ((theta - upper) / range)^2 for
// the support phase's right knee, bent backwards by 0.05 rad past its lower limit 0 (range
// 2.5 rad), and the margin tightening it by 10 % of the range.
TEST(PhysicalPenalty, MatchesItsDefinitionOnAJointPositionBound) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  ProblemWorkspace ws(p);
  PhysicalConstraints c;
  c.joint_limits = true;
  c.weight = 7.0;
  Eigen::VectorXd z = validState(p);
  z(p.xs() + 1) = 0.5;    // the left knee well inside its range
  z(p.xs() + 3) = -0.05;  // the right knee past its lower limit
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(p.nv());
  PhysicalPenalty without(p, c);
  const double g = 0.05 / 2.5;
  EXPECT_NEAR(penalty(without, ws, z, v), 7.0 * 0.4 * p.period * g * g, 1e-12);
  c.margin = 0.1;
  PhysicalPenalty with(p, c);
  // Every other bound stays inside its tightened range: only the right knee's lower one counts.
  EXPECT_NEAR(penalty(with, ws, z, v), 7.0 * 0.4 * p.period * (g + 0.1) * (g + 0.1), 1e-12);
}

// The margin tightens a bound: torques a little inside their limits are violated at a 10 %
// margin by the documented amount, and the gradient stays exact.
TEST(PhysicalPenalty, MarginTightensTheBounds) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  ProblemWorkspace ws(p);
  PhysicalConstraints c;
  c.torque_limits = true;
  c.weight = 7.0;
  const Eigen::VectorXd z = validState(p);
  // Scaled controls whose largest torque is 95 % of the limit (bisection on the scale).
  auto largestTorque = [&](double scale) {
    EXPECT_TRUE(phaseDynamics(p, ws, z, scale * violatingControls(p), false));
    return std::max(ws.support.n.cwiseAbs().maxCoeff(), ws.flight.n.cwiseAbs().maxCoeff());
  };
  double low = 0.0, high = 1.0;
  for (int k = 0; k < 60; ++k)
    (largestTorque(0.5 * (low + high)) < 0.95 * 150.0 ? low : high) = 0.5 * (low + high);
  const Eigen::VectorXd v = low * violatingControls(p);
  PhysicalPenalty without(p, c);
  ASSERT_EQ(penalty(without, ws, z, v), 0.0);
  ASSERT_NEAR(largestTorque(low), 0.95 * 150.0, 1e-6);
  c.margin = 0.1;
  PhysicalPenalty with(p, c);
  const double alpha = z(p.alpha());
  double expected = 0.0;
  for (int j = 0; j < p.model->n_actuated; ++j) {
    for (const auto& [n, weight] : {std::pair{ws.support.n(j), alpha * p.period},
                                    std::pair{ws.flight.n(j), (1 - alpha) * p.period}}) {
      const double g = std::abs(n) / 150.0 - 1.0 + 0.1;
      if (g > 0.0) expected += 7.0 * weight * g * g;
    }
  }
  EXPECT_NEAR(penalty(with, ws, z, v), expected, 1e-12 * expected);
  expectExactGradients(with, ws, z, v);
}

// bolzaDynamics leaves in the workspace the phases' dynamics the integrand reads: after it, the
// integrand gives the same numbers as after phaseDynamics alone.
TEST(PhysicalPenalty, ReadsThePhasesBolzaDynamicsLeaves) {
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
  ASSERT_TRUE(physical.integrand(ws, z, reused, &dz_reused, &dv_reused));
  EXPECT_EQ(own, reused);
  EXPECT_EQ(dz_own, dz_reused);
  EXPECT_EQ(dv_own, dv_reused);
}

// Each phase's share, as an integration of that phase alone evaluates it: the shares of the
// right-hand side, the costs and the penalty, with their gradients, add up to the whole (to
// rounding: 1e-12 of the largest entry), and a phase's share leaves the other phase's rows of
// f, A and B and its controls' gradients exactly zero.
TEST(PhysicalPenalty, ThePhasesSharesAddUpToTheWhole) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  ProblemWorkspace ws(p);
  PhysicalPenalty physical(p, allOn());
  const Eigen::VectorXd z = violatingState(p);
  const Eigen::VectorXd v = violatingControls(p);
  const int na = p.model->n_actuated;
  struct Share {
    Eigen::VectorXd f, dz_cost, dv_cost, dz_reg, dv_reg, dz_pen, dv_pen;
    Eigen::MatrixXd A, B;
    double cost = 0.0, reg = 0.0, pen = 0.0;
  };
  auto share = [&](Phases phases) {
    Share s{Eigen::VectorXd(p.nz),   Eigen::VectorXd(p.nz),       Eigen::VectorXd(p.nv()),
            Eigen::VectorXd(p.nz),   Eigen::VectorXd(p.nv()),     Eigen::VectorXd(p.nz),
            Eigen::VectorXd(p.nv()), Eigen::MatrixXd(p.nz, p.nz), Eigen::MatrixXd(p.nz, p.nv())};
    EXPECT_TRUE(bolzaDynamics(p, ws, z, v, s.f, &s.A, &s.B, phases));
    s.cost = runningCost(p, CostOptions{CostType::kPositiveWork, 1.0}, ws, z, &s.dz_cost,
                         &s.dv_cost, phases);
    s.reg = torqueRegularisation(p, 1e-3, ws, &s.dz_reg, &s.dv_reg, phases);
    EXPECT_TRUE(physical.integrand(ws, z, s.pen, &s.dz_pen, &s.dv_pen, phases));
    return s;
  };
  const Share whole = share(Phases::kBoth);
  const Share support = share(Phases::kSupport);
  const Share flight = share(Phases::kFlight);
  auto expectSum = [](const auto& a, const auto& b, const auto& sum, const char* what) {
    const double scale = std::max(1.0, sum.cwiseAbs().maxCoeff());
    EXPECT_LE((a + b - sum).cwiseAbs().maxCoeff(), 1e-12 * scale) << what;
  };
  expectSum(support.f, flight.f, whole.f, "f");
  expectSum(support.A, flight.A, whole.A, "A");
  expectSum(support.B, flight.B, whole.B, "B");
  expectSum(support.dz_cost, flight.dz_cost, whole.dz_cost, "cost dz");
  expectSum(support.dv_cost, flight.dv_cost, whole.dv_cost, "cost dv");
  expectSum(support.dz_reg, flight.dz_reg, whole.dz_reg, "regularisation dz");
  expectSum(support.dv_reg, flight.dv_reg, whole.dv_reg, "regularisation dv");
  expectSum(support.dz_pen, flight.dz_pen, whole.dz_pen, "penalty dz");
  expectSum(support.dv_pen, flight.dv_pen, whole.dv_pen, "penalty dv");
  EXPECT_NEAR(support.cost + flight.cost, whole.cost, 1e-12 * std::abs(whole.cost));
  EXPECT_NEAR(support.reg + flight.reg, whole.reg, 1e-12 * std::abs(whole.reg));
  EXPECT_NEAR(support.pen + flight.pen, whole.pen, 1e-12 * std::abs(whole.pen));
  EXPECT_GT(support.pen, 0.0);  // both phases violate something at this point
  EXPECT_GT(flight.pen, 0.0);
  // Each share is zero outside its phase.
  const int flight_rows = 2 * p.nq;
  EXPECT_TRUE(support.f.segment(p.xf(), flight_rows).isZero(0.0));
  EXPECT_TRUE(flight.f.head(2 * p.ns).isZero(0.0));
  EXPECT_TRUE(support.A.middleRows(p.xf(), flight_rows).isZero(0.0));
  EXPECT_TRUE(flight.A.topRows(2 * p.ns).isZero(0.0));
  EXPECT_TRUE(support.dv_pen.tail(na).isZero(0.0));
  EXPECT_TRUE(flight.dv_pen.head(na).isZero(0.0));
  EXPECT_TRUE(support.dz_pen.segment(p.xf(), flight_rows).isZero(0.0));
  EXPECT_TRUE(flight.dz_pen.head(2 * p.ns).isZero(0.0));
}

}  // namespace
}  // namespace gaitopt
