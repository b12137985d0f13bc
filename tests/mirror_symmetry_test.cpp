// The bundled models are left/right symmetric and their catalog mirror maps are pure joint-name
// swaps: reflecting a state through the world x-z plane (swap mirrored joints; on a free base
// also negate base_y, base_yaw and base_roll) reflects the dynamics exactly.
#include <gtest/gtest.h>

#include "api/model_catalog.hpp"
#include "core/dynamics/rnea.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

// The signed permutation P of the reflection: x_mirrored = P x, and forces map the same way.
Eigen::MatrixXd reflection(const Model& model, const api::BundledModel& entry) {
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(model.nq, model.nq);
  for (const auto& [left, right] : entry.mirror) {
    const int l = model.requireCoordinateIndex(left);
    const int r = model.requireCoordinateIndex(right);
    P(l, l) = P(r, r) = 0.0;
    P(l, r) = P(r, l) = 1.0;
  }
  if (model.base == FloatingBase::kFree) {
    for (const char* flipped : {"base_y", "base_yaw", "base_roll"}) {
      const int i = model.requireCoordinateIndex(flipped);
      P(i, i) = -1.0;
    }
  }
  return P;
}

TEST(MirrorSymmetry, ReflectedStateHasReflectedInverseDynamics) {
  const api::ModelCatalog catalog = api::ModelCatalog::load(GAITOPT_MODELS_DIR);
  for (const api::BundledModel& entry : catalog.models()) {
    const auto model = catalog.build(entry, entry.bases.front());
    Workspace ws(*model);
    const Eigen::MatrixXd P = reflection(*model, entry);
    std::mt19937 rng(51);
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
      const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
      const Eigen::VectorXd xdd = testing::randomVelocities(*model, rng);
      const Eigen::VectorXd tau = rnea(*model, ws, x, xd, xdd);
      const Eigen::VectorXd tau_mirrored = rnea(*model, ws, P * x, P * xd, P * xdd);
      EXPECT_LT((tau_mirrored - P * tau).cwiseAbs().maxCoeff(),
                1e-10 * (1 + tau.cwiseAbs().maxCoeff()))
          << entry.name;
    }
  }
}

}  // namespace
}  // namespace gaitopt
