#include "core/dynamics/support_dynamics.hpp"

#include <gtest/gtest.h>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/crba.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/rnea.hpp"
#include "tests/support/finite_difference.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

using testing::centralDifference;
using testing::relativeError;

class SupportDynamicsTest : public testing::BundledModelTest {};

// The result satisfies the full model with the ground force (eq. 1) and keeps the stance
// foot at the origin with zero velocity and acceleration (eq. 2-4).
TEST_P(SupportDynamicsTest, SatisfiesFullModelAndContact) {
  Workspace ws(*model);
  SupportDynamics out(*model);
  std::mt19937 rng(21);
  for (int trial = 0; trial < 10; ++trial) {
    const int stance = trial % 2;
    const Eigen::VectorXd xs = testing::randomCoordinates(*model, rng).head(ns);
    const Eigen::VectorXd xsd = testing::randomVelocities(*model, rng).head(ns);
    const Eigen::VectorXd n = testing::randomVector(na, 50.0, rng);
    EXPECT_TRUE(supportForwardDynamics(*model, ws, stance, xs, xsd, n, out));
    EXPECT_EQ(out.x.head(ns), xs);

    forwardKinematics(*model, ws, out.x, out.xd, out.xdd);
    EXPECT_LT(testing::constraintRows(*model, contactPosition(*model, ws.tree, stance)).norm(),
              1e-14);
    EXPECT_LT(testing::constraintRows(*model, contactVelocity(*model, ws.tree, stance)).norm(),
              1e-13);
    EXPECT_LT(testing::constraintRows(*model, contactAcceleration(*model, ws.tree, stance)).norm(),
              1e-10);

    const Eigen::MatrixXd Jc = contactJacobian(*model, ws, stance);
    Eigen::VectorXd u = Jc.transpose() * out.grf;
    u.head(na) += n;
    EXPECT_LT(relativeError(rnea(*model, ws, out.x, out.xd, out.xdd), u), 1e-10);
  }
}

// The completion leaves the tree of a forward pass at the completed state (found at p = 0 and
// translated: translateBase), and the bias from that tree is the bias from a pass of its own.
// Equal to rounding: 1e-14 relative to each quantity's size.
TEST_P(SupportDynamicsTest, CompletionLeavesTheTreeOfTheCompletedState) {
  Workspace ws(*model);
  Workspace fresh(*model);
  std::mt19937 rng(23);
  for (int trial = 0; trial < 6; ++trial) {
    const int stance = trial % 2;
    Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
    Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
    completeSupportState<double>(*model, ws.tree, stance, x, xd);
    forwardKinematics(*model, fresh, x, xd);
    for (std::size_t i = 0; i < model->bodies.size(); ++i) {
      const double scale = 1.0 + fresh.tree.worldMbody[i].p.norm();
      EXPECT_LT((ws.tree.worldMbody[i].p - fresh.tree.worldMbody[i].p).norm(), 1e-14 * scale)
          << model->bodies[i].link_name;
      EXPECT_LT((ws.tree.worldMbody[i].R - fresh.tree.worldMbody[i].R).norm(), 1e-14);
      EXPECT_LT((ws.tree.parentMbody[i].p - fresh.tree.parentMbody[i].p).norm(), 1e-14 * scale);
      const double speed = 1.0 + fresh.tree.v[i].v.norm() + fresh.tree.v[i].w.norm();
      EXPECT_LT((ws.tree.v[i].v - fresh.tree.v[i].v).norm(), 1e-14 * speed);
      EXPECT_LT((ws.tree.v[i].w - fresh.tree.v[i].w).norm(), 1e-14 * speed);
    }
    const Eigen::VectorXd from_tree = nonLinearEffectsFromKinematics(*model, ws, xd);
    EXPECT_LT(relativeError(from_tree, nonLinearEffects(*model, fresh, x, xd)), 1e-14);
  }
}

// The reduced equations of eq. 5 built explicitly, H_s xdd_s + C_s xd_s + g_s = u_s with
// x = Z x_s + (0, p): an independent derivation of the support accelerations.
TEST_P(SupportDynamicsTest, MatchesReducedEquationsOfMotion) {
  Workspace ws(*model);
  SupportDynamics out(*model);
  std::mt19937 rng(22);
  const Eigen::VectorXd xs = testing::randomCoordinates(*model, rng).head(ns);
  const Eigen::VectorXd xsd = testing::randomVelocities(*model, rng).head(ns);
  const Eigen::VectorXd n = testing::randomVector(na, 50.0, rng);
  EXPECT_TRUE(supportForwardDynamics(*model, ws, 0, xs, xsd, n, out));

  const Eigen::MatrixXd H = crba(*model, ws, out.x);
  const Eigen::VectorXd b = nonLinearEffects(*model, ws, out.x, out.xd);
  const Eigen::MatrixXd Jc = contactJacobian(*model, ws, 0);
  const Eigen::MatrixXd Jc_dot = contactJacobianTimeDerivative(*model, ws, 0);
  // xd = Z xd_s with Z = [I; -[J R]]; xdd = Z xdd_s - [0; Jc_dot xd].
  Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(model->nq, ns);
  Z.topRows(ns).setIdentity();
  Z.bottomRows(model->n_position) = -Jc.leftCols(ns);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(model->nq);
  e.tail(model->n_position) = -Jc_dot * out.xd;
  const Eigen::MatrixXd Hs = Z.transpose() * H * Z;
  Eigen::VectorXd us = Eigen::VectorXd::Zero(ns);
  us.head(na) = n;
  const Eigen::VectorXd xdd_s = Hs.ldlt().solve(us - Z.transpose() * (b + H * e));
  EXPECT_LT(relativeError(out.xdd.head(ns), xdd_s), 1e-10);
  EXPECT_LT(relativeError(out.xd, Z * xsd), 1e-13);
}

// The analytic residual derivatives (through the state completion) against forward-mode
// differentiation of the completion, the RNEA pass and the contact acceleration: equal to
// 1e-10 relative to each matrix's largest entry, for both stances.
TEST_P(SupportDynamicsTest, AnalyticResidualDerivativesMatchForwardModeDifferentiation) {
  Workspace ws(*model);
  std::mt19937 rng(29);
  for (int trial = 0; trial < 20; ++trial) {
    const int stance = trial % 2;
    const Eigen::VectorXd xs = testing::randomCoordinates(*model, rng).head(ns);
    const Eigen::VectorXd xsd = testing::randomVelocities(*model, rng).head(ns);
    const Eigen::VectorXd xdd = testing::randomVector(model->nq, 5.0, rng);
    const Eigen::VectorXd grf = testing::randomVector(model->contact_dim(), 300.0, rng);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(model->nq), xd = Eigen::VectorXd::Zero(model->nq);
    x.head(ns) = xs;
    xd.head(ns) = xsd;
    completeSupportState<double>(*model, ws.tree, stance, x, xd);
    supportResidualDerivatives(*model, ws, stance, xd, xdd, grf);
    const Eigen::MatrixXd res = ws.dres_dstate.leftCols(2 * ns);
    const Eigen::MatrixXd con = ws.dcon_dstate.leftCols(2 * ns);
    supportResidualDerivativesAD(*model, ws, stance, xs, xsd, xdd, grf);
    const Eigen::MatrixXd res_ad = ws.dres_dstate.leftCols(2 * ns);
    const Eigen::MatrixXd con_ad = ws.dcon_dstate.leftCols(2 * ns);
    EXPECT_LT((res - res_ad).cwiseAbs().maxCoeff(), 1e-10 * res_ad.cwiseAbs().maxCoeff())
        << "stance " << stance;
    EXPECT_LT((con - con_ad).cwiseAbs().maxCoeff(), 1e-10 * con_ad.cwiseAbs().maxCoeff())
        << "stance " << stance << "\nanalytic\n"
        << con << "\nAD\n"
        << con_ad;
  }
}

// d(xdd_s, grf) / d(x_s, xd_s, n) against central differences (relative error below 1e-6).
TEST_P(SupportDynamicsTest, DerivativesMatchFiniteDifferences) {
  Workspace ws(*model);
  SupportDynamics out(*model), probe(*model);
  std::mt19937 rng(23);
  for (int trial = 0; trial < 4; ++trial) {
    const int stance = trial % 2;
    const Eigen::VectorXd xs = testing::randomCoordinates(*model, rng).head(ns);
    const Eigen::VectorXd xsd = testing::randomVelocities(*model, rng).head(ns);
    const Eigen::VectorXd n = testing::randomVector(na, 50.0, rng);
    EXPECT_TRUE(supportForwardDynamicsDerivatives(*model, ws, stance, xs, xsd, n, out));
    // Accelerations and ground force checked apart, each against its own scale.
    auto accelerations = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& v,
                             const Eigen::VectorXd& t) {
      EXPECT_TRUE(supportForwardDynamics(*model, ws, stance, a, v, t, probe));
      return Eigen::VectorXd(probe.xdd.head(ns));
    };
    auto force = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& v, const Eigen::VectorXd& t) {
      EXPECT_TRUE(supportForwardDynamics(*model, ws, stance, a, v, t, probe));
      return Eigen::VectorXd(probe.grf);
    };
    EXPECT_LT(
        relativeError(out.dxdd_dxs,
                      centralDifference(
                          [&](const Eigen::VectorXd& y) { return accelerations(y, xsd, n); }, xs)),
        1e-6);
    EXPECT_LT(
        relativeError(out.dxdd_dxsd,
                      centralDifference(
                          [&](const Eigen::VectorXd& y) { return accelerations(xs, y, n); }, xsd)),
        1e-6);
    EXPECT_LT(
        relativeError(out.dxdd_dn,
                      centralDifference(
                          [&](const Eigen::VectorXd& y) { return accelerations(xs, xsd, y); }, n)),
        1e-6);
    EXPECT_LT(relativeError(out.dgrf_dxs,
                            centralDifference(
                                [&](const Eigen::VectorXd& y) { return force(y, xsd, n); }, xs)),
              1e-6);
    EXPECT_LT(relativeError(out.dgrf_dxsd,
                            centralDifference(
                                [&](const Eigen::VectorXd& y) { return force(xs, y, n); }, xsd)),
              1e-6);
    EXPECT_LT(relativeError(out.dgrf_dn,
                            centralDifference(
                                [&](const Eigen::VectorXd& y) { return force(xs, xsd, y); }, n)),
              1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(Models, SupportDynamicsTest, testing::bundledModels(),
                         testing::bundledModelName);

}  // namespace
}  // namespace gaitopt
