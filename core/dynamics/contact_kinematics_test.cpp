#include "core/dynamics/contact_kinematics.hpp"

#include <gtest/gtest.h>

#include "core/dynamics/kinematics.hpp"
#include "tests/support/finite_difference.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

using testing::centralDifference;
using testing::relativeError;

class ContactKinematics : public ::testing::TestWithParam<testing::ModelFactory> {
 protected:
  void SetUp() override { model = GetParam()(); }
  Eigen::VectorXd position(Workspace& ws, int c, const Eigen::VectorXd& x) {
    forwardKinematics(*model, ws, x);
    return testing::constraintRows(*model, contactPosition(*model, ws.tree, c));
  }
  Eigen::VectorXd velocity(Workspace& ws, int c, const Eigen::VectorXd& x,
                           const Eigen::VectorXd& xd) {
    forwardKinematics(*model, ws, x, xd);
    return testing::constraintRows(*model, contactVelocity(*model, ws.tree, c));
  }
  std::shared_ptr<const Model> model;
};

// Derivatives against central differences, relative error below 1e-6 (relativeError: largest
// entry of the difference over the largest entry, floor 1).
TEST_P(ContactKinematics, JacobiansMatchFiniteDifferences) {
  Workspace ws(*model);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
    const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
    for (int c = 0; c < static_cast<int>(model->contacts.size()); ++c) {
      forwardKinematics(*model, ws, x, xd);
      const Eigen::MatrixXd Jc = contactJacobian(*model, ws, c);
      const Eigen::MatrixXd Jc_dot = contactJacobianTimeDerivative(*model, ws, c);
      const Eigen::MatrixXd dv_dx = contactVelocityDerivative(*model, ws, c, x, xd);

      EXPECT_LT(
          relativeError(Jc, centralDifference(
                                [&](const Eigen::VectorXd& y) { return position(ws, c, y); }, x)),
          1e-6);
      // The base-position block of Jc = [J, R, I] is the identity (eq. 3).
      EXPECT_TRUE(Jc.rightCols(model->n_position).isIdentity(0.0));
      // Velocity is Jc xd, and its derivative w.r.t. xd is Jc.
      EXPECT_LT(relativeError(velocity(ws, c, x, xd), Jc * xd), 1e-13);
      EXPECT_LT(
          relativeError(dv_dx,
                        centralDifference(
                            [&](const Eigen::VectorXd& y) { return velocity(ws, c, y, xd); }, x)),
          1e-6);
      // Jc_dot = d/dt Jc(x + t xd) at t = 0.
      const Eigen::MatrixXd Jc_dot_fd = centralDifference(
          [&](const Eigen::VectorXd& t) {
            forwardKinematics(*model, ws, x + t(0) * xd);
            const Eigen::MatrixXd J = contactJacobian(*model, ws, c);
            return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(J.data(), J.size()));
          },
          Eigen::VectorXd::Zero(1));
      EXPECT_LT(
          relativeError(Eigen::Map<const Eigen::VectorXd>(Jc_dot.data(), Jc_dot.size()), Jc_dot_fd),
          1e-6);
      // The classical acceleration of the point is Jc xdd + Jc_dot xd (eq. 4).
      const Eigen::VectorXd xdd = testing::randomVector(model->nq, 3.0, rng);
      forwardKinematics(*model, ws, x, xd, xdd);
      const Eigen::VectorXd acc =
          testing::constraintRows(*model, contactAcceleration(*model, ws.tree, c));
      EXPECT_LT(relativeError(acc, Jc * xdd + Jc_dot * xd), 1e-12);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, ContactKinematics, testing::bundledModels(),
                         testing::bundledModelName);

}  // namespace
}  // namespace gaitopt
