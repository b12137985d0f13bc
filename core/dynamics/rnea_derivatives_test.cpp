#include "core/dynamics/rnea_derivatives.hpp"

#include <gtest/gtest.h>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/rnea.hpp"
#include "tests/support/finite_difference.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

class RneaDerivatives : public ::testing::TestWithParam<testing::ModelFactory> {};

// d tau / d(x, xd), with and without a contact force, against central differences
// (relative error below 1e-6, see relativeError).
TEST_P(RneaDerivatives, MatchFiniteDifferences) {
  const auto model = GetParam()();
  Workspace ws(*model);
  std::mt19937 rng(5);
  const int nq = model->nq;
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
    const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
    const Eigen::VectorXd xdd = testing::randomVector(nq, 5.0, rng);
    const Eigen::VectorXd f = testing::randomVector(model->contact_dim(), 300.0, rng);
    for (int contact : {-1, 1}) {
      const Eigen::MatrixXd d = rneaDerivatives(*model, ws, x, xd, xdd, contact, f.data());
      Eigen::VectorXd state(2 * nq);
      state << x, xd;
      const Eigen::MatrixXd d_fd = testing::centralDifference(
          [&](const Eigen::VectorXd& s) {
            rneaPass<double>(*model, ws.tree, s.data(), s.data() + nq, xdd.data(), kGravityOffset,
                             contact, f.data());
            return Eigen::VectorXd(ws.tree.tau);
          },
          state);
      EXPECT_LT(testing::relativeError(d, d_fd), 1e-6) << "contact " << contact;
    }
  }
}

// From the placements in the tree the derivatives are those of a pass of their own, bit for bit
// when the tree is at x (the bias's pass left it there), and not when it is elsewhere.
TEST_P(RneaDerivatives, FromThePlacementsInTheTreeTheyAreTheSame) {
  const auto model = GetParam()();
  Workspace ws(*model);
  std::mt19937 rng(13);
  const int nq = model->nq;
  const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
  const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
  const Eigen::VectorXd xdd = testing::randomVector(nq, 5.0, rng);
  const Eigen::VectorXd f = testing::randomVector(model->contact_dim(), 300.0, rng);
  for (int contact : {-1, 0}) {
    const Eigen::MatrixXd fresh = rneaDerivatives(*model, ws, x, xd, xdd, contact, f.data());
    forwardKinematics(*model, ws, testing::randomCoordinates(*model, rng));
    EXPECT_NE(rneaDerivativesFromPlacements(*model, ws, xd, xdd, contact, f.data()), fresh);
    nonLinearEffects(*model, ws, x, xd);
    const Eigen::MatrixXd reused =
        rneaDerivativesFromPlacements(*model, ws, xd, xdd, contact, f.data());
    EXPECT_EQ(reused, fresh) << "contact " << contact;
  }
}

// The analytic derivatives against forward-mode differentiation of the RNEA pass itself, with
// and without a contact force: equal to 1e-10 relative to the matrix's largest entry (both are
// exact; what is left is rounding), and the analytic pass's forces are RNEA's.
TEST_P(RneaDerivatives, AnalyticMatchForwardModeDifferentiation) {
  const auto model = GetParam()();
  Workspace ws(*model);
  std::mt19937 rng(11);
  const int nq = model->nq;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
    const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
    const Eigen::VectorXd xdd = testing::randomVector(nq, 5.0, rng);
    const Eigen::VectorXd f = testing::randomVector(model->contact_dim(), 300.0, rng);
    for (int contact : {-1, 0, 1}) {
      const Eigen::MatrixXd analytic = rneaDerivatives(*model, ws, x, xd, xdd, contact, f.data());
      const Eigen::MatrixXd ad = rneaDerivativesAD(*model, ws, x, xd, xdd, contact, f.data());
      const double scale = ad.cwiseAbs().maxCoeff();
      EXPECT_LT((analytic - ad).cwiseAbs().maxCoeff(), 1e-10 * scale)
          << "contact " << contact << "\nanalytic\n"
          << analytic << "\nAD\n"
          << ad;
    }
  }
}

// The contact point's velocity and acceleration derivatives against forward-mode
// differentiation: of the velocity pass (d/dx), the contact Jacobian (d velocity / d xd) and the
// contact acceleration of the RNEA pass (both), to 1e-10 relative.
TEST_P(RneaDerivatives, ContactMotionDerivativesMatchForwardModeDifferentiation) {
  const auto model = GetParam()();
  Workspace ws(*model);
  std::mt19937 rng(13);
  const int nq = model->nq;
  const int nc = model->contact_dim();
  const auto near = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    return (a - b).cwiseAbs().maxCoeff() <= 1e-10 * b.cwiseAbs().maxCoeff();
  };
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
    const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
    const Eigen::VectorXd xdd = testing::randomVector(nq, 5.0, rng);
    for (int contact = 0; contact < static_cast<int>(model->contacts.size()); ++contact) {
      rneaDerivatives(*model, ws, x, xd, xdd);
      contactMotionDerivatives(*model, ws, contact);
      const Eigen::MatrixXd dv = ws.dvc_dstate;
      const Eigen::MatrixXd da = ws.dac_dstate;
      EXPECT_TRUE(near(dv.leftCols(nq), contactVelocityDerivative(*model, ws, contact, x, xd)));
      forwardKinematics(*model, ws, x);
      EXPECT_TRUE(near(dv.rightCols(nq), contactJacobian(*model, ws, contact)));
      Eigen::MatrixXd da_ad(nc, 2 * nq);
      for (int start = 0; start < 2 * nq; start += kDualDirections) {
        VectorX<Dual> q(nq), qd(nq), qdd(nq);
        for (int i = 0; i < nq; ++i) {
          q(i) = constantDual(x(i));
          qd(i) = constantDual(xd(i));
          qdd(i) = constantDual(xdd(i));
        }
        const int count = std::min(kDualDirections, 2 * nq - start);
        for (int k = 0; k < count; ++k) {
          const int d = start + k;
          (d < nq ? q(d) : qd(d - nq)).derivatives()(k) = 1.0;
        }
        forwardPass<Dual>(*model, ws.tree_ad, q.data(), qd.data(), qdd.data(), kWorldPlacements);
        const spatial::Vec3<Dual> a = contactAcceleration(*model, ws.tree_ad, contact);
        for (int r = 0; r < nc; ++r)
          da_ad.row(r).segment(start, count) =
              a(model->contactAxis(r)).derivatives().head(count).transpose();
      }
      EXPECT_TRUE(near(da, da_ad)) << "analytic\n" << da << "\nAD\n" << da_ad;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, RneaDerivatives, testing::bundledModels(),
                         testing::bundledModelName);

}  // namespace
}  // namespace gaitopt
