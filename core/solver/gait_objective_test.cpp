#include "core/solver/gait_objective.hpp"

#include <gtest/gtest.h>

#include "tests/support/finite_difference.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

// Packing round-trips, the support ratio stays in (0, 1) for any logit, and the control
// metric integrates 1 over tau in [0, 1] for every column, whatever M.
TEST(GaitObjective, PackingAndMetric) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  for (int M : {5, 17}) {
    AdjointGradient adjoint(p, M);
    const double scale = 50.0;
    GaitObjective objective(adjoint, scale);
    const Eigen::VectorXd z0p = testing::runningTestPoint(p);
    const Eigen::MatrixXd V = Eigen::MatrixXd::Random(M, p.nv());
    Eigen::VectorXd z0p_back;
    Eigen::MatrixXd V_back;
    objective.unpack(objective.pack(z0p, V), z0p_back, V_back);
    EXPECT_LT((z0p_back - z0p).norm(), 1e-15);
    EXPECT_EQ(V_back, V);
    Eigen::VectorXd y = objective.pack(z0p, V);
    for (double a : {-40.0, 0.0, 40.0}) {
      y(p.nz0() - 1) = a;
      objective.unpack(y, z0p_back, V_back);
      EXPECT_GT(z0p_back(p.nz0() - 1), 0.0);
      EXPECT_LT(z0p_back(p.nz0() - 1), 1.0);
    }
    const Eigen::VectorXd w = objective.metric();
    EXPECT_TRUE((w.array() > 0.0).all());
    EXPECT_NEAR(w.segment(p.nz0(), M).sum() * scale * scale, 1.0, 1e-14);
    EXPECT_NEAR(w.tail(M).sum() * scale * scale, 1.0, 1e-14);
    EXPECT_EQ(w.head(p.nz0()), Eigen::VectorXd::Ones(p.nz0()));
  }
}

// The gradient in y, the logit of alpha included, against central differences.
TEST(GaitObjective, GradientMatchesFiniteDifferences) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  const int M = 6;
  AdjointOptions options;
  options.rtol = options.atol = 1e-12;
  options.rtol_adjoint = options.atol_adjoint = 1e-12;
  AdjointGradient adjoint(p, M, options);
  GaitObjective objective(adjoint, 50.0);
  Eigen::MatrixXd V(M, p.nv());
  for (int k = 0; k < M; ++k) {
    for (int j = 0; j < p.nv(); ++j) V(k, j) = 4.0 * std::sin(0.9 * k + 0.5 * j);
  }
  const Eigen::VectorXd y = objective.pack(testing::runningTestPoint(p), V);
  double f;
  Eigen::VectorXd g;
  ASSERT_TRUE(objective.evaluate(y, &f, &g)) << objective.lastStatus().message;
  const Eigen::MatrixXd g_fd = testing::centralDifference(
      [&](const Eigen::VectorXd& yy) {
        double ff = 0.0;
        EXPECT_TRUE(objective.evaluate(yy, &ff, nullptr));
        return Eigen::VectorXd::Constant(1, ff);
      },
      y, 1e-5);
  // Relative to the largest component (the take-off penalty dominates at this point).
  EXPECT_LT((g.transpose() - g_fd).cwiseAbs().maxCoeff() / g_fd.cwiseAbs().maxCoeff(), 1e-5);
  const int a = p.nz0() - 1;
  EXPECT_NEAR(g(a), g_fd(0, a), 1e-4 * std::abs(g_fd(0, a)) + 1e-6 * g_fd.cwiseAbs().maxCoeff());
}

// A held support ratio: the logit's entry of the gradient and of the take-off Jacobian is
// exactly zero (so no step moves alpha), every other entry is the free objective's.
TEST(GaitObjective, HeldSupportRatioHasNoDerivatives) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  const int M = 6;
  AdjointGradient adjoint(p, M);
  GaitObjective free_objective(adjoint, 50.0);
  GaitObjective held_objective(adjoint, 50.0, true);
  const Eigen::MatrixXd V = Eigen::MatrixXd::Constant(M, p.nv(), 3.0);
  const Eigen::VectorXd y = free_objective.pack(testing::runningTestPoint(p), V);
  const int a = p.nz0() - 1;
  double f_free, f_held;
  Eigen::VectorXd g_free, g_held;
  ASSERT_TRUE(free_objective.evaluate(y, &f_free, &g_free));
  ASSERT_TRUE(held_objective.evaluate(y, &f_held, &g_held));
  EXPECT_EQ(f_held, f_free);
  EXPECT_NE(g_free(a), 0.0);
  EXPECT_EQ(g_held(a), 0.0);
  g_free(a) = 0.0;
  EXPECT_EQ(g_held, g_free);
  Eigen::MatrixXd J_free, J_held;
  ASSERT_TRUE(free_objective.takeoffJacobian(y, J_free).ok);
  ASSERT_TRUE(held_objective.takeoffJacobian(y, J_held).ok);
  EXPECT_GT(J_free.col(a).norm(), 0.0);
  EXPECT_EQ(J_held.col(a).norm(), 0.0);
  J_free.col(a).setZero();
  EXPECT_EQ(J_held, J_free);
}

}  // namespace
}  // namespace gaitopt
