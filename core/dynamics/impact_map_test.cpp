#include "core/dynamics/impact_map.hpp"

#include <gtest/gtest.h>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/crba.hpp"
#include "core/dynamics/energy.hpp"
#include "core/dynamics/kinematics.hpp"
#include "tests/support/finite_difference.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

using testing::centralDifference;
using testing::relativeError;

class ImpactMapTest : public ::testing::TestWithParam<testing::ModelFactory> {};

// A perfectly inelastic landing: the landing point stops, kinetic energy never rises (it
// falls by exactly the energy of the velocity jump), momentum changes by the impulse, and
// angular momentum about the landing point is conserved (the impulse acts there).
TEST_P(ImpactMapTest, ConservationLaws) {
  const auto model = GetParam()();
  Workspace ws(*model);
  ImpactMap out(*model);
  std::mt19937 rng(31);
  for (int trial = 0; trial < 20; ++trial) {
    const int contact = trial % 2;
    const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
    const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
    EXPECT_TRUE(impactMap(*model, ws, contact, x, xd, out));

    forwardKinematics(*model, ws, x, out.xd_post);
    const Eigen::Vector3d y = contactPosition(*model, ws.tree, contact);
    EXPECT_LT(contactVelocity(*model, ws.tree, contact).norm(), 1e-12);

    const double ke_pre = kineticEnergy(*model, ws, x, xd);
    const double ke_post = kineticEnergy(*model, ws, x, out.xd_post);
    const Eigen::MatrixXd H = crba(*model, ws, x);
    const Eigen::VectorXd jump = xd - out.xd_post;
    EXPECT_LE(ke_post, ke_pre + 1e-12);
    EXPECT_NEAR(ke_pre - ke_post, 0.5 * jump.dot(H * jump), 1e-10 * ke_pre);

    const Momentum m_pre = momentum(*model, ws, x, xd);
    const Momentum m_post = momentum(*model, ws, x, out.xd_post);
    Eigen::Vector3d impulse_W = Eigen::Vector3d::Zero();
    for (int r = 0; r < model->contact_dim(); ++r)
      impulse_W(model->contactAxis(r)) = out.impulse(r);
    EXPECT_LT((m_post.linear_W - m_pre.linear_W - impulse_W).norm(),
              1e-10 * (1 + impulse_W.norm()));
    EXPECT_LT((m_post.angularAbout(y) - m_pre.angularAbout(y)).norm(),
              1e-10 * (1 + m_pre.angularAbout(y).norm()));
  }
}

// d(xd_post, impulse) / d(x, xd_pre) against central differences (relative error below 1e-6).
TEST_P(ImpactMapTest, DerivativesMatchFiniteDifferences) {
  const auto model = GetParam()();
  Workspace ws(*model);
  ImpactMap out(*model), probe(*model);
  std::mt19937 rng(32);
  for (int trial = 0; trial < 4; ++trial) {
    const int contact = trial % 2;
    const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
    const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
    EXPECT_TRUE(impactMapDerivatives(*model, ws, contact, x, xd, out));
    // Velocities and impulse checked apart, each against its own scale.
    auto velocity = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& v) {
      EXPECT_TRUE(impactMap(*model, ws, contact, a, v, probe));
      return Eigen::VectorXd(probe.xd_post);
    };
    auto impulse = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& v) {
      EXPECT_TRUE(impactMap(*model, ws, contact, a, v, probe));
      return Eigen::VectorXd(probe.impulse);
    };
    EXPECT_LT(relativeError(
                  out.dxdpost_dx,
                  centralDifference([&](const Eigen::VectorXd& y) { return velocity(y, xd); }, x)),
              1e-6);
    EXPECT_LT(relativeError(
                  out.dxdpost_dxd,
                  centralDifference([&](const Eigen::VectorXd& y) { return velocity(x, y); }, xd)),
              1e-6);
    EXPECT_LT(relativeError(
                  out.dimpulse_dx,
                  centralDifference([&](const Eigen::VectorXd& y) { return impulse(y, xd); }, x)),
              1e-6);
    EXPECT_LT(relativeError(
                  out.dimpulse_dxd,
                  centralDifference([&](const Eigen::VectorXd& y) { return impulse(x, y); }, xd)),
              1e-6);
  }
}

// The analytic residual derivatives against forward-mode differentiation, to 1e-10 of each
// matrix's largest entry, landing on either foot.
TEST_P(ImpactMapTest, AnalyticResidualDerivativesMatchForwardModeDifferentiation) {
  const auto model = GetParam()();
  Workspace ws(*model);
  ImpactMap out(*model);
  std::mt19937 rng(37);
  const int nq = model->nq;
  for (int trial = 0; trial < 20; ++trial) {
    const int contact = trial % 2;
    const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
    const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
    ASSERT_TRUE(impactMap(*model, ws, contact, x, xd, out));
    impactResidualDerivatives(*model, ws, contact, x, xd, out);
    const Eigen::MatrixXd res = ws.dres_dstate.leftCols(nq);
    const Eigen::MatrixXd con = ws.dcon_dstate.leftCols(nq);
    impactResidualDerivativesAD(*model, ws, contact, x, xd, out);
    const Eigen::MatrixXd res_ad = ws.dres_dstate.leftCols(nq);
    const Eigen::MatrixXd con_ad = ws.dcon_dstate.leftCols(nq);
    EXPECT_LT((res - res_ad).cwiseAbs().maxCoeff(), 1e-10 * res_ad.cwiseAbs().maxCoeff());
    EXPECT_LT((con - con_ad).cwiseAbs().maxCoeff(), 1e-10 * con_ad.cwiseAbs().maxCoeff());
  }
}

INSTANTIATE_TEST_SUITE_P(Models, ImpactMapTest, testing::bundledModels(),
                         testing::bundledModelName);

}  // namespace
}  // namespace gaitopt
