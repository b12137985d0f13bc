#include "core/dynamics/flight_dynamics.hpp"

#include <gtest/gtest.h>

#include "core/dynamics/rnea.hpp"
#include "tests/support/finite_difference.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

using testing::centralDifference;
using testing::relativeError;

class FlightDynamicsTest : public ::testing::TestWithParam<testing::ModelFactory> {};

// Forward dynamics inverts inverse dynamics: RNEA(x, xd, xdd) = (n, 0, 0), eq. 7.
TEST_P(FlightDynamicsTest, InvertsInverseDynamics) {
  const auto model = GetParam()();
  Workspace ws(*model);
  FlightDynamics out(*model);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
    const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
    const Eigen::VectorXd n = testing::randomVector(model->n_actuated, 50.0, rng);
    EXPECT_TRUE(flightForwardDynamics(*model, ws, x, xd, n, out));
    Eigen::VectorXd u = Eigen::VectorXd::Zero(model->nq);
    u.head(model->n_actuated) = n;
    EXPECT_LT(relativeError(rnea(*model, ws, x, xd, out.xdd), u), 1e-11);
  }
}

// d xdd / d(x, xd, n) against central differences (relative error below 1e-6).
TEST_P(FlightDynamicsTest, DerivativesMatchFiniteDifferences) {
  const auto model = GetParam()();
  Workspace ws(*model);
  FlightDynamics out(*model), probe(*model);
  std::mt19937 rng(4);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
    const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
    const Eigen::VectorXd n = testing::randomVector(model->n_actuated, 50.0, rng);
    EXPECT_TRUE(flightForwardDynamicsDerivatives(*model, ws, x, xd, n, out));
    auto xdd = [&](const Eigen::VectorXd& xx, const Eigen::VectorXd& vv,
                   const Eigen::VectorXd& nn) {
      EXPECT_TRUE(flightForwardDynamics(*model, ws, xx, vv, nn, probe));
      return Eigen::VectorXd(probe.xdd);
    };
    EXPECT_LT(
        relativeError(out.dxdd_dx, centralDifference(
                                       [&](const Eigen::VectorXd& y) { return xdd(y, xd, n); }, x)),
        1e-6);
    EXPECT_LT(relativeError(
                  out.dxdd_dxd,
                  centralDifference([&](const Eigen::VectorXd& y) { return xdd(x, y, n); }, xd)),
              1e-6);
    EXPECT_LT(
        relativeError(out.dxdd_dn, centralDifference(
                                       [&](const Eigen::VectorXd& y) { return xdd(x, xd, y); }, n)),
        1e-6);
  }
}

// At base_pitch = pi/2 the ZYX Euler angles of the free base are singular: H loses rank and
// the call says so instead of returning garbage.
TEST(FlightDynamicsSingularity, EulerSingularityIsReported) {
  const auto model = testing::biped12();
  Workspace ws(*model);
  FlightDynamics out(*model);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(model->nq);
  x(model->coordinateIndex("base_pitch")) = M_PI / 2;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model->nq);
  EXPECT_FALSE(flightForwardDynamics(*model, ws, x, zero, zero.head(model->n_actuated), out));
  x(model->coordinateIndex("base_pitch")) = 0.3;
  EXPECT_TRUE(flightForwardDynamics(*model, ws, x, zero, zero.head(model->n_actuated), out));
}

INSTANTIATE_TEST_SUITE_P(Models, FlightDynamicsTest, testing::bundledModels(),
                         testing::bundledModelName);

}  // namespace
}  // namespace gaitopt
