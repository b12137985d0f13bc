#include "core/problem/gait_problem.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/energy.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/support_dynamics.hpp"
#include "core/model/model_error.hpp"
#include "core/model/urdf_parser.hpp"
#include "core/problem/bolza_dynamics.hpp"
#include "core/problem/landing_state.hpp"
#include "core/problem/running_cost.hpp"
#include "core/problem/takeoff_continuity.hpp"
#include "tests/support/finite_difference.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

using testing::centralDifference;
using testing::relativeError;

const std::vector<std::pair<std::string, std::string>> kMirror = {{"left_hip", "right_hip"},
                                                                  {"left_knee", "right_knee"}};

// A plausible independent initial state: legs apart, moving forward and falling.
Eigen::VectorXd randomZ0p(const GaitProblem& p, std::mt19937& rng) {
  Eigen::VectorXd z0p = testing::randomVector(p.nz0(), 0.4, rng);
  z0p.segment(p.ns, p.nq) = testing::randomVector(p.nq, 1.5, rng);
  z0p(p.nz0() - 1) = 0.4;  // alpha
  return z0p;
}

Eigen::VectorXd randomZ(const GaitProblem& p, std::mt19937& rng) {
  Eigen::VectorXd z = testing::randomVector(p.nz, 0.5, rng);
  z(p.alpha()) = 0.35;
  return z;
}

TEST(GaitProblem, LayoutAndMirror) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  EXPECT_EQ(p.ns, 5);
  EXPECT_EQ(p.nq, 7);
  EXPECT_EQ(p.nz, 4 * 4 + 9);  // 4N + 9 for a planar base (the reference's 4N + 19 is 3D)
  EXPECT_EQ(p.mirror, (std::vector<int>{2, 3, 0, 1}));
}

TEST(GaitProblem, BadProblemsNameTheItem) {
  const auto model = testing::fiveLinkRunner();
  // The item (and entry) a spec is rejected for, or the missing name of a ModelError.
  auto rejected = [&](const GaitSpec& spec, std::shared_ptr<const Model> m = nullptr) {
    try {
      makeGaitProblem(m ? m : model, spec);
    } catch (const ProblemError& e) {
      return std::to_string(static_cast<int>(e.field())) + "/" + std::to_string(e.index()) + "/" +
             std::to_string(e.part());
    } catch (const ModelError& e) {
      return "model:" + e.subject();
    }
    return std::string("no error");
  };
  auto item = [](ProblemField f, int index = -1, int part = -1) {
    return std::to_string(static_cast<int>(f)) + "/" + std::to_string(index) + "/" +
           std::to_string(part);
  };
  using F = ProblemField;
  const GaitSpec good = testing::fiveLinkRunningSpec();
  EXPECT_EQ(rejected(good), "no error");
  GaitSpec s = good;
  s.stride = 0.0;
  EXPECT_EQ(rejected(s), item(F::kStride));
  s.stride = std::numeric_limits<double>::infinity();
  EXPECT_EQ(rejected(s), item(F::kStride));
  s = good;
  s.period = -1.0;
  EXPECT_EQ(rejected(s), item(F::kPeriod));
  s = good;
  s.landing = "nose";
  EXPECT_EQ(rejected(s), "model:nose");
  s = good;
  s.landing = "left_foot";
  EXPECT_EQ(rejected(s), item(F::kContacts));
  s = good;
  s.mirror = {{"left_hip", "right_hip"}, {"left_hip", "right_knee"}};
  EXPECT_EQ(rejected(s), item(F::kMirror));
  s.mirror = {{"left_hip", "right_hip"}, {"left_knee", "base_x"}};
  EXPECT_EQ(rejected(s), item(F::kMirror, 1, 1));
  s.mirror = {{"left_hip", "right_hip"}, {"elbow", "right_knee"}};
  EXPECT_EQ(rejected(s), item(F::kMirror, 1, 0));
  s.mirror = {{"left_hip", "left_hip"}};
  EXPECT_EQ(rejected(s), item(F::kMirror, 0));
  s.mirror = {{"left_hip", "right_knee"}, {"left_knee", "right_hip"}};  // not a leg swap
  EXPECT_EQ(rejected(s), item(F::kMirror));
  s.mirror = {{"left_hip", "right_hip"}};  // the knees left unpaired
  EXPECT_EQ(rejected(s), item(F::kMirror));
  // Repeated and reversed pairs are the same map.
  s.mirror = {{"right_hip", "left_hip"}, {"left_knee", "right_knee"}, {"left_hip", "right_hip"}};
  EXPECT_EQ(rejected(s), "no error");
  EXPECT_EQ(rejected(good, testing::biped12()), item(F::kMirror, 0, 0));  // no 'left_hip' there
}

TEST(GaitProblem, FeetOnOneLegAreRejected) {
  // A second contact on the left leg: the left thigh's knee end.
  ModelOptions options;
  options.contacts = {{"left_foot", "left_shin", {0.0, 0.0, -0.3}},
                      {"left_knee_point", "left_thigh", {0.0, 0.0, -0.3}}};
  const auto model = parseUrdf(testing::readModelFile("five_link_runner.urdf"), options);
  GaitSpec s = testing::fiveLinkRunningSpec();
  s.landing = "left_knee_point";
  s.mirror.clear();
  try {
    makeGaitProblem(model, s);
    FAIL() << "no error";
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.field(), ProblemField::kContacts);
    EXPECT_NE(std::string(e.what()).find("two legs"), std::string::npos) << e.what();
  }
}

// eq. 22-25: the landing foot at (S, 0), the flight posture the mirrored support posture, the
// support velocity leaving the new stance foot at rest, and the impact losing energy.
TEST(LandingState, SatisfiesLandingConditions) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  ProblemWorkspace ws(p);
  Workspace probe(*p.model);
  std::mt19937 rng(61);
  Eigen::VectorXd z0(p.nz);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd z0p = randomZ0p(p, rng);
    ASSERT_TRUE(landingState(p, ws, z0p, z0, nullptr));
    const Eigen::VectorXd xf0 = z0.segment(p.xf(), p.nq);
    forwardKinematics(*p.model, probe, xf0);
    const Eigen::Vector3d y = contactPosition(*p.model, probe.tree, p.landing);
    EXPECT_NEAR(y.x(), p.stride, 1e-14);
    EXPECT_NEAR(y.z(), 0.0, 1e-14);
    EXPECT_EQ(xf0(0), z0p(2));  // left_hip of the flight = right_hip of the support
    EXPECT_EQ(xf0(4), z0p(4));  // base_pitch unchanged
    // The next step, in swapped labels: its stance foot (our landing foot) does not move.
    Eigen::VectorXd x(p.nq), xd(p.nq);
    x.head(p.ns) = z0.segment(p.xs(), p.ns);
    xd.head(p.ns) = z0.segment(p.xsd(), p.ns);
    completeSupportState<double>(*p.model, probe.tree, p.stance, x, xd);
    forwardKinematics(*p.model, probe, x, xd);
    EXPECT_LT(contactVelocity(*p.model, probe.tree, p.stance).norm(), 1e-12);
    EXPECT_LE(kineticEnergy(*p.model, probe, x, xd),
              kineticEnergy(*p.model, probe, xf0, z0.segment(p.xfd(), p.nq)) + 1e-12);
  }
}

// d z0 / d z0' (eq. 43) against central differences (relative error below 1e-6).
TEST(LandingState, JacobianMatchesFiniteDifferences) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  ProblemWorkspace ws(p);
  std::mt19937 rng(62);
  Eigen::VectorXd z0(p.nz);
  Eigen::MatrixXd D(p.nz, p.nz0());
  const Eigen::VectorXd z0p = randomZ0p(p, rng);
  ASSERT_TRUE(landingState(p, ws, z0p, z0, &D));
  const Eigen::MatrixXd D_fd = centralDifference(
      [&](const Eigen::VectorXd& y) {
        Eigen::VectorXd out(p.nz);
        EXPECT_TRUE(landingState(p, ws, y, out, nullptr));
        return out;
      },
      z0p);
  EXPECT_LT(relativeError(D, D_fd), 1e-6);
}

// d f / d z (eq. 35) and d f / d v (eq. 40) against central differences.
TEST(BolzaDynamics, JacobiansMatchFiniteDifferences) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  ProblemWorkspace ws(p);
  std::mt19937 rng(63);
  const Eigen::VectorXd z = randomZ(p, rng);
  const Eigen::VectorXd v = testing::randomVector(p.nv(), 40.0, rng);
  Eigen::VectorXd f(p.nz);
  Eigen::MatrixXd A(p.nz, p.nz), B(p.nz, p.nv());
  ASSERT_TRUE(bolzaDynamics(p, ws, z, v, f, &A, &B));
  auto rhs = [&](const Eigen::VectorXd& zz, const Eigen::VectorXd& vv) {
    Eigen::VectorXd out(p.nz);
    EXPECT_TRUE(bolzaDynamics(p, ws, zz, vv, out, nullptr, nullptr));
    return out;
  };
  EXPECT_LT(
      relativeError(A, centralDifference([&](const Eigen::VectorXd& y) { return rhs(y, v); }, z)),
      1e-6);
  EXPECT_LT(
      relativeError(B, centralDifference([&](const Eigen::VectorXd& y) { return rhs(z, y); }, v)),
      1e-6);
  // The support rows are alpha T times the support accelerations, the flight rows (alpha - 1) T.
  EXPECT_NEAR(f(p.xs()), p.period * z(p.alpha()) * z(p.xsd()), 1e-14);
  EXPECT_NEAR(f(p.xf()), p.period * (z(p.alpha()) - 1.0) * z(p.xfd()), 1e-14);
}

// An integrand of the torques as a function of (z, v): the hybrid dynamics first.

// Gradients of an integrand w.r.t. z and v against central differences, relative error below
// `bound`.
template <typename Integrand>
void expectGradients(const GaitProblem& p, const Eigen::VectorXd& z, const Eigen::VectorXd& v,
                     Integrand&& integrand, double bound) {
  ProblemWorkspace ws(p);
  Eigen::VectorXd gz(p.nz), gv(p.nv());
  ASSERT_TRUE(phaseDynamics(p, ws, z, v, true));
  integrand(ws, z, &gz, &gv);
  auto f = [&](const Eigen::VectorXd& zz, const Eigen::VectorXd& vv) {
    EXPECT_TRUE(phaseDynamics(p, ws, zz, vv, false));
    return Eigen::VectorXd::Constant(1, integrand(ws, zz, nullptr, nullptr));
  };
  EXPECT_LT(relativeError(gz.transpose(),
                          centralDifference([&](const Eigen::VectorXd& y) { return f(y, v); }, z)),
            bound);
  EXPECT_LT(relativeError(gv.transpose(),
                          centralDifference([&](const Eigen::VectorXd& y) { return f(z, y); }, v)),
            bound);
}

// eq. 41-42, with the torques of the hybrid dynamics, against central differences of eq. 18 on
// both bases; the torque regularisation likewise.
TEST(NetWorkIntegrand, GradientsMatchFiniteDifferences) {
  for (const GaitProblem& p :
       {testing::fiveLinkRunningProblem(), testing::biped12RunningProblem()}) {
    SCOPED_TRACE(p.model->name);
    std::mt19937 rng(64);
    const Eigen::VectorXd z = randomZ(p, rng);
    const Eigen::VectorXd v = testing::randomVector(p.nv(), 40.0, rng);
    expectGradients(
        p, z, v,
        [&](ProblemWorkspace& ws, const Eigen::VectorXd& zz, Eigen::VectorXd* dz,
            Eigen::VectorXd* dv) { return netWorkIntegrand(p, ws, zz, dz, dv); },
        1e-7);
    expectGradients(
        p, z, v,
        [&](ProblemWorkspace& ws, const Eigen::VectorXd&, Eigen::VectorXd* dz,
            Eigen::VectorXd* dv) { return torqueRegularisation(p, 1e-3, ws, dz, dv); },
        1e-7);
  }
}

// Every cost's gradients against central differences; positive work tends to the positive
// part of the power as the smoothing goes to zero, and net work equals eq. 18.
TEST(RunningCost, GradientsMatchFiniteDifferences) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  std::mt19937 rng(66);
  const Eigen::VectorXd z = randomZ(p, rng);
  const Eigen::VectorXd v = testing::randomVector(p.nv(), 40.0, rng);
  for (CostType type : {CostType::kNetWork, CostType::kPositiveWork, CostType::kTorqueSquared}) {
    const CostOptions cost{type, 1.0};
    expectGradients(
        p, z, v,
        [&](ProblemWorkspace& ws, const Eigen::VectorXd& zz, Eigen::VectorXd* dz,
            Eigen::VectorXd* dv) { return runningCost(p, cost, ws, zz, dz, dv); },
        1e-7);
  }
  ProblemWorkspace ws(p);
  ASSERT_TRUE(phaseDynamics(p, ws, z, v, false));
  EXPECT_EQ(runningCost(p, {CostType::kNetWork, 1.0}, ws, z, nullptr, nullptr),
            netWorkIntegrand(p, ws, z, nullptr, nullptr));
  // Positive work with a vanishing smoothing: alpha T sum max(0, P_s) + (1 - alpha) T sum max(0,
  // P_f), the powers of the hybrid dynamics' torques.
  const int na = p.model->n_actuated;
  const double alpha = z(p.alpha());
  double exact = 0.0;
  for (int i = 0; i < na; ++i) {
    exact += alpha * p.period * std::max(0.0, z(p.xsd() + i) * ws.support.n(i));
    exact += (1.0 - alpha) * p.period * std::max(0.0, z(p.xfd() + i) * ws.flight.n(i));
  }
  EXPECT_NEAR(runningCost(p, {CostType::kPositiveWork, 1e-9}, ws, z, nullptr, nullptr), exact,
              1e-8);
  EXPECT_GE(runningCost(p, {CostType::kPositiveWork, 1.0}, ws, z, nullptr, nullptr), exact);
}

// The take-off residual vanishes for a flight state equal to the completed support state, and
// its Jacobian (eq. 44 is 2 W c^T dc/dz1) matches central differences.
TEST(TakeoffContinuity, ResidualAndJacobian) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  ProblemWorkspace ws(p);
  Workspace probe(*p.model);
  std::mt19937 rng(65);
  Eigen::VectorXd z1 = randomZ(p, rng);
  Eigen::VectorXd x(p.nq), xd(p.nq);
  x.head(p.ns) = z1.segment(p.xs(), p.ns);
  xd.head(p.ns) = z1.segment(p.xsd(), p.ns);
  completeSupportState<double>(*p.model, probe.tree, p.stance, x, xd);
  z1.segment(p.xf(), p.nq) = x;
  z1.segment(p.xfd(), p.nq) = xd;
  Eigen::VectorXd c(2 * p.nq);
  takeoffResidual(p, ws, z1, c, nullptr);
  EXPECT_LT(c.norm(), 1e-15);

  z1 = randomZ(p, rng);
  Eigen::MatrixXd D(2 * p.nq, p.nz);
  takeoffResidual(p, ws, z1, c, &D);
  const Eigen::MatrixXd D_fd = centralDifference(
      [&](const Eigen::VectorXd& y) {
        Eigen::VectorXd out(2 * p.nq);
        takeoffResidual(p, ws, y, out, nullptr);
        return out;
      },
      z1);
  EXPECT_LT(relativeError(D, D_fd), 1e-6);
}

}  // namespace
}  // namespace gaitopt
