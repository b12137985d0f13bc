#include "core/dynamics/inertia_factorization.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include "core/dynamics/crba.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

class InertiaFactorization : public ::testing::TestWithParam<testing::ModelFactory> {};

// Solves agree with a dense factorisation, for a vector and a block of right-hand sides.
TEST_P(InertiaFactorization, SolvesLikeDenseCholesky) {
  const auto model = GetParam()();
  Workspace ws(*model);
  std::mt19937 rng(71);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::MatrixXd H = crba(*model, ws, testing::randomCoordinates(*model, rng));
    ASSERT_TRUE(factorInertiaMatrix(*model, ws));
    Eigen::MatrixXd B = Eigen::MatrixXd::Random(model->nq, 5);
    const Eigen::MatrixXd X_dense = H.llt().solve(B);
    solveInertia(*model, ws, B);
    EXPECT_LT((B - X_dense).cwiseAbs().maxCoeff(), 1e-11 * X_dense.cwiseAbs().maxCoeff());
    Eigen::VectorXd b = Eigen::VectorXd::Random(model->nq);
    const Eigen::VectorXd x_dense = H.llt().solve(b);
    solveInertia(*model, ws, b);
    EXPECT_LT((b - x_dense).cwiseAbs().maxCoeff(), 1e-11 * x_dense.cwiseAbs().maxCoeff());
  }
}

// Joints on different branches (the two legs) stay uncoupled in the factor: no fill-in.
TEST(InertiaFactorizationSparsity, LegsDoNotFillIn) {
  const auto model = testing::biped12();
  Workspace ws(*model);
  std::mt19937 rng(72);
  crba(*model, ws, testing::randomCoordinates(*model, rng));
  ASSERT_TRUE(factorInertiaMatrix(*model, ws));
  const int left_knee = model->coordinateIndex("left_knee");
  const int right_knee = model->coordinateIndex("right_knee");
  EXPECT_EQ(ws.H_ltdl(left_knee, right_knee), 0.0);
  EXPECT_EQ(ws.H_ltdl(right_knee, left_knee), 0.0);
}

TEST(InertiaFactorizationSingularity, EulerSingularityIsRejected) {
  const auto model = testing::biped12();
  Workspace ws(*model);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(model->nq);
  x(model->coordinateIndex("base_pitch")) = M_PI / 2;
  crba(*model, ws, x);
  EXPECT_FALSE(factorInertiaMatrix(*model, ws));
}

INSTANTIATE_TEST_SUITE_P(Models, InertiaFactorization, testing::bundledModels(),
                         testing::bundledModelName);

}  // namespace
}  // namespace gaitopt
