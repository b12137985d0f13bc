// One immutable Model shared by several threads, each with its own Workspace, gives exactly
// the results of a single thread: the Model is never written after parseUrdf.
#include <gtest/gtest.h>

#include <thread>

#include "core/dynamics/flight_dynamics.hpp"
#include "core/dynamics/impact_map.hpp"
#include "core/dynamics/support_dynamics.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

// A digest of the phase dynamics and their derivatives at a sequence of random states.
Eigen::VectorXd digest(const Model& model, int states) {
  Workspace ws(model);
  FlightDynamics flight(model);
  SupportDynamics support(model);
  ImpactMap impact(model);
  std::mt19937 rng(81);
  const int ns = model.n_support();
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(4);
  for (int i = 0; i < states; ++i) {
    const Eigen::VectorXd x = testing::randomCoordinates(model, rng);
    const Eigen::VectorXd xd = testing::randomVelocities(model, rng);
    const Eigen::VectorXd n = testing::randomVector(model.n_actuated, 20.0, rng);
    EXPECT_TRUE(flightForwardDynamicsDerivatives(model, ws, x, xd, n, flight));
    EXPECT_TRUE(
        supportForwardDynamicsDerivatives(model, ws, 0, x.head(ns), xd.head(ns), n, support));
    EXPECT_TRUE(impactMapDerivatives(model, ws, 1, x, xd, impact));
    sum(0) += flight.dxdd_dx.sum() + flight.xdd.sum();
    sum(1) += support.dxdd_dxs.sum() + support.grf.sum();
    sum(2) += impact.dxdpost_dx.sum() + impact.impulse.sum();
    sum(3) += support.dgrf_dxsd.sum();
  }
  return sum;
}

class ThreadSafety : public ::testing::TestWithParam<testing::ModelFactory> {};

TEST_P(ThreadSafety, SharedModelPerThreadWorkspace) {
  const auto model = GetParam()();
  const Eigen::VectorXd reference = digest(*model, 30);
  std::vector<Eigen::VectorXd> results(4);
  std::vector<std::thread> threads;
  for (auto& r : results) threads.emplace_back([&] { r = digest(*model, 30); });
  for (auto& t : threads) t.join();
  for (const auto& r : results) EXPECT_EQ(r, reference);  // bit for bit
}

INSTANTIATE_TEST_SUITE_P(Models, ThreadSafety, testing::bundledModels(), testing::bundledModelName);

}  // namespace
}  // namespace gaitopt
