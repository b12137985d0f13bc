#include "core/dynamics/hybrid_dynamics.hpp"

#include <gtest/gtest.h>

#include "core/dynamics/flight_dynamics.hpp"
#include "core/dynamics/support_dynamics.hpp"
#include "tests/support/finite_difference.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

using testing::centralDifference;
using testing::relativeError;

class HybridDynamicsTest : public testing::BundledModelTest {};

// The torques the hybrid dynamics find, given to the forward dynamics, give back the prescribed
// joint accelerations and the same base accelerations (and ground force), to 1e-10 relative.
TEST_P(HybridDynamicsTest, TorquesReproduceThePrescribedAccelerations) {
  Workspace ws(*model);
  FlightHybrid flight(*model);
  FlightDynamics forward(*model);
  SupportHybrid support(*model);
  SupportDynamics forward_support(*model);
  std::mt19937 rng(91);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
    const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
    const Eigen::VectorXd u = testing::randomVector(na, 30.0, rng);
    ASSERT_TRUE(flightHybridDynamics(*model, ws, x, xd, u, flight));
    EXPECT_EQ(flight.xdd.head(na), u);
    ASSERT_TRUE(flightForwardDynamics(*model, ws, x, xd, flight.n, forward));
    EXPECT_LT(relativeError(forward.xdd, flight.xdd), 1e-10);

    const int stance = trial % 2;
    ASSERT_TRUE(supportHybridDynamics(*model, ws, stance, x.head(ns), xd.head(ns), u, support));
    EXPECT_EQ(support.xdd.head(na), u);
    ASSERT_TRUE(supportForwardDynamics(*model, ws, stance, x.head(ns), xd.head(ns), support.n,
                                       forward_support));
    EXPECT_LT(relativeError(forward_support.xdd, support.xdd), 1e-10);
    EXPECT_LT(relativeError(forward_support.grf, support.grf), 1e-10);
    EXPECT_LT(relativeError(forward_support.x, support.x), 1e-14);
  }
}

// Every derivative against central differences (step 1e-6; bound 1e-6 relative, as for the
// forward dynamics' derivatives).
TEST_P(HybridDynamicsTest, FlightDerivativesMatchFiniteDifferences) {
  Workspace ws(*model);
  FlightHybrid out(*model), probe(*model);
  std::mt19937 rng(92);
  const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
  const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
  const Eigen::VectorXd u = testing::randomVector(na, 30.0, rng);
  ASSERT_TRUE(flightHybridDynamicsDerivatives(*model, ws, x, xd, u, out));
  auto eval = [&](const Eigen::VectorXd& xx, const Eigen::VectorXd& vv, const Eigen::VectorXd& uu,
                  bool torques) {
    EXPECT_TRUE(flightHybridDynamics(*model, ws, xx, vv, uu, probe));
    return torques ? probe.n : probe.xdd;
  };
  for (const bool torques : {false, true}) {
    SCOPED_TRACE(torques ? "n" : "xdd");
    const Eigen::MatrixXd dx =
        centralDifference([&](const auto& y) { return eval(y, xd, u, torques); }, x);
    const Eigen::MatrixXd dxd =
        centralDifference([&](const auto& y) { return eval(x, y, u, torques); }, xd);
    const Eigen::MatrixXd du =
        centralDifference([&](const auto& y) { return eval(x, xd, y, torques); }, u);
    EXPECT_LT(relativeError(torques ? out.dn_dx : out.dxdd_dx, dx), 1e-6);
    EXPECT_LT(relativeError(torques ? out.dn_dxd : out.dxdd_dxd, dxd), 1e-6);
    EXPECT_LT(relativeError(torques ? out.dn_du : out.dxdd_du, du), 1e-6);
  }
}

TEST_P(HybridDynamicsTest, SupportDerivativesMatchFiniteDifferences) {
  Workspace ws(*model);
  SupportHybrid out(*model), probe(*model);
  std::mt19937 rng(93);
  const Eigen::VectorXd xs = testing::randomCoordinates(*model, rng).head(ns);
  const Eigen::VectorXd xsd = testing::randomVelocities(*model, rng).head(ns);
  const Eigen::VectorXd u = testing::randomVector(na, 30.0, rng);
  for (const int stance : {0, 1}) {
    SCOPED_TRACE(stance);
    ASSERT_TRUE(supportHybridDynamicsDerivatives(*model, ws, stance, xs, xsd, u, out));
    // 0: xdd_s, 1: n, 2: grf
    auto eval = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b, const Eigen::VectorXd& c,
                    int what) {
      EXPECT_TRUE(supportHybridDynamics(*model, ws, stance, a, b, c, probe));
      return what == 0 ? Eigen::VectorXd(probe.xdd.head(ns)) : what == 1 ? probe.n : probe.grf;
    };
    const Eigen::MatrixXd* wrt[3][3] = {{&out.dxdd_dxs, &out.dxdd_dxsd, &out.dxdd_du},
                                        {&out.dn_dxs, &out.dn_dxsd, &out.dn_du},
                                        {&out.dgrf_dxs, &out.dgrf_dxsd, &out.dgrf_du}};
    for (int what = 0; what < 3; ++what) {
      SCOPED_TRACE(what);
      EXPECT_LT(relativeError(
                    *wrt[what][0],
                    centralDifference([&](const auto& y) { return eval(y, xsd, u, what); }, xs)),
                1e-6);
      EXPECT_LT(relativeError(
                    *wrt[what][1],
                    centralDifference([&](const auto& y) { return eval(xs, y, u, what); }, xsd)),
                1e-6);
      EXPECT_LT(relativeError(
                    *wrt[what][2],
                    centralDifference([&](const auto& y) { return eval(xs, xsd, y, what); }, u)),
                1e-6);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, HybridDynamicsTest, testing::bundledModels(),
                         testing::bundledModelName);

}  // namespace
}  // namespace gaitopt
