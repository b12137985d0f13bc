#include "core/dynamics/rnea_derivatives.hpp"

#include <gtest/gtest.h>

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

INSTANTIATE_TEST_SUITE_P(Models, RneaDerivatives, testing::bundledModels(),
                         testing::bundledModelName);

}  // namespace
}  // namespace gaitopt
