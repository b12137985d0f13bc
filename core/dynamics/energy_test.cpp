#include "core/dynamics/energy.hpp"

#include <gtest/gtest.h>

#include "core/dynamics/crba.hpp"
#include "tests/support/finite_difference.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

class EnergyTest : public ::testing::TestWithParam<testing::ModelFactory> {};

// Linear momentum is total mass times the velocity of the centre of mass; the momentum
// (angular about the origin, linear) of a free-floating robot is the base rows of H xd mapped
// to the world, so it is checked here through the translation rows: p = H_p xd.
TEST_P(EnergyTest, MomentumMatchesCentreOfMassAndInertiaMatrix) {
  const auto model = GetParam()();
  Workspace ws(*model);
  std::mt19937 rng(41);
  const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
  const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
  const Momentum m = momentum(*model, ws, x, xd);
  const Eigen::MatrixXd com_rate = testing::centralDifference(
      [&](const Eigen::VectorXd& t) {
        return Eigen::VectorXd(momentum(*model, ws, x + t(0) * xd, xd).com_W);
      },
      Eigen::VectorXd::Zero(1));
  EXPECT_LT((m.linear_W - model->total_mass * com_rate.col(0)).norm(),
            1e-7 * (1 + m.linear_W.norm()));

  const Eigen::VectorXd Hxd = crba(*model, ws, x) * xd;
  const int base_x = model->coordinateIndex("base_x");
  const int base_z = model->coordinateIndex("base_z");
  EXPECT_NEAR(Hxd(base_x), m.linear_W.x(), 1e-11 * (1 + m.linear_W.norm()));
  EXPECT_NEAR(Hxd(base_z), m.linear_W.z(), 1e-11 * (1 + m.linear_W.norm()));
}

INSTANTIATE_TEST_SUITE_P(Models, EnergyTest, testing::bundledModels(), testing::bundledModelName);

}  // namespace
}  // namespace gaitopt
