// Bundled models and random states for the tests.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <memory>
#include <random>
#include <string>

#include "core/model/model.hpp"
#include "core/problem/gait_problem.hpp"

namespace gaitopt::testing {

// The text of a file under models/ (GAITOPT_MODELS_DIR).
std::string readModelFile(const std::string& file_name);

// The reference's five-link runner on a planar base, contacts left_foot and right_foot.
std::shared_ptr<const Model> fiveLinkRunner();
// The 12-joint 3D biped on a free base, contacts left_foot and right_foot.
std::shared_ptr<const Model> biped12();

// The reference's running step on the five-link runner: stance left_foot, landing
// right_foot, hips and knees mirrored, S = 0.5 m, T = 0.5 s (Table 1).
inline GaitSpec fiveLinkRunningSpec() {
  GaitSpec spec;
  spec.stance = "left_foot";
  spec.landing = "right_foot";
  spec.mirror = {{"left_hip", "right_hip"}, {"left_knee", "right_knee"}};
  spec.stride = 0.5;
  spec.period = 0.5;
  return spec;
}
GaitProblem fiveLinkRunningProblem();
// The same step on the 3D biped: its legs mirrored (a pure name swap), S = 0.5 m, T = 0.5 s.
GaitProblem biped12RunningProblem();
// A non-optimal, physically plausible z0' of it: hips apart and knees bent at landing, the
// pre-landing flight moving forward at 1 m/s and falling, alpha = 0.4; on a free base (the
// biped12 step) every joint a little off zero and the base tilted and moving sideways too.
Eigen::VectorXd runningTestPoint(const GaitProblem& problem);

// Parameter of the tests that run on every bundled model.
using ModelFactory = std::shared_ptr<const Model> (*)();
inline auto bundledModels() { return ::testing::Values(&fiveLinkRunner, &biped12); }
inline std::string bundledModelName(const ::testing::TestParamInfo<ModelFactory>& info) {
  return info.param == &fiveLinkRunner ? "FiveLink" : "Biped12";
}
// A test on every bundled model, loaded with its support-state and actuated sizes.
class BundledModelTest : public ::testing::TestWithParam<ModelFactory> {
 protected:
  void SetUp() override {
    model = GetParam()();
    ns = model->n_support();
    na = model->n_actuated;
  }
  std::shared_ptr<const Model> model;
  int ns = 0, na = 0;
};

// A random state away from singularities: joint angles and base orientation in
// [-0.6, 0.6] rad, base position in [-1, 1] m, velocities in [-2, 2] per second.
Eigen::VectorXd randomCoordinates(const Model& model, std::mt19937& rng);
Eigen::VectorXd randomVelocities(const Model& model, std::mt19937& rng);
Eigen::VectorXd randomVector(int n, double scale, std::mt19937& rng);

// The contact-constraint rows (Model::contactAxis) of a world vector: (x, z) planar, all free.
Eigen::VectorXd constraintRows(const Model& model, const Eigen::Vector3d& w);

}  // namespace gaitopt::testing
