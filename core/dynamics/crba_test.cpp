#include "core/dynamics/crba.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "core/dynamics/energy.hpp"
#include "core/dynamics/rnea.hpp"
#include "tests/support/finite_difference.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

class Crba : public ::testing::TestWithParam<testing::ModelFactory> {};

// H is symmetric positive definite; column j is RNEA(e_j) - RNEA(0) at zero velocity; and
// (1/2) xd^T H xd is the kinetic energy summed body by body.
TEST_P(Crba, SymmetricPositiveDefiniteAndConsistentWithRnea) {
  const auto model = GetParam()();
  Workspace ws(*model);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
    const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
    const Eigen::MatrixXd H = crba(*model, ws, x);
    EXPECT_EQ((H - H.transpose()).cwiseAbs().maxCoeff(), 0.0);
    const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H).eigenvalues()(0);
    EXPECT_GT(smallest, 1e-6);

    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model->nq);
    const Eigen::VectorXd g = rnea(*model, ws, x, zero, zero);
    Eigen::MatrixXd H_rnea(model->nq, model->nq);
    for (int j = 0; j < model->nq; ++j) {
      H_rnea.col(j) = rnea(*model, ws, x, zero, Eigen::VectorXd::Unit(model->nq, j)) - g;
    }
    EXPECT_LT(testing::relativeError(H, H_rnea), 1e-13);
    EXPECT_NEAR(0.5 * xd.dot(H * xd), kineticEnergy(*model, ws, x, xd),
                1e-12 * (1 + xd.dot(H * xd)));
  }
}

// The gravity part of the bias is the gradient of the potential energy.
TEST_P(Crba, GravityIsGradientOfPotentialEnergy) {
  const auto model = GetParam()();
  Workspace ws(*model);
  std::mt19937 rng(8);
  const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model->nq);
  const Eigen::VectorXd g = nonLinearEffects(*model, ws, x, zero);
  const Eigen::MatrixXd dV = testing::centralDifference(
      [&](const Eigen::VectorXd& y) {
        return Eigen::VectorXd::Constant(1, potentialEnergy(*model, ws, y));
      },
      x);
  EXPECT_LT(testing::relativeError(g.transpose(), dV), 1e-8);
}

// Without gravity the bias is C(x, xd) xd, and the power it absorbs is half the rate of
// change of xd^T H xd along the motion: xd^T C xd = (1/2) xd^T H_dot xd.
TEST_P(Crba, CoriolisPowerBalance) {
  const auto model = GetParam()();
  Workspace ws(*model);
  std::mt19937 rng(9);
  const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
  const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model->nq);
  const Eigen::VectorXd g = nonLinearEffects(*model, ws, x, zero);
  const Eigen::VectorXd Cxd = nonLinearEffects(*model, ws, x, xd) - g;
  const Eigen::MatrixXd H_dot = testing::centralDifference(
      [&](const Eigen::VectorXd& t) {
        return Eigen::VectorXd::Constant(1, xd.dot(crba(*model, ws, x + t(0) * xd) * xd));
      },
      Eigen::VectorXd::Zero(1));
  EXPECT_NEAR(xd.dot(Cxd), 0.5 * H_dot(0, 0), 1e-6 * std::abs(H_dot(0, 0)));
}

INSTANTIATE_TEST_SUITE_P(Models, Crba, testing::bundledModels(), testing::bundledModelName);

}  // namespace
}  // namespace gaitopt
