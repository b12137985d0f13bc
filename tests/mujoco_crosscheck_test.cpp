// Cross-check of H and of the bias C xd + g against MuJoCo, which loads the same URDF with its
// own parser, on a virtual floating base equal to ours (tests/support/mujoco_urdf.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <memory>
#include <random>
#include <string>

#include "core/dynamics/crba.hpp"
#include "core/dynamics/flight_dynamics.hpp"
#include "core/dynamics/rnea.hpp"
#include "core/dynamics/workspace.hpp"
#include "tests/support/finite_difference.hpp"
#include "tests/support/mujoco_urdf.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt::testing {
namespace {

constexpr int kStates = 20;
constexpr double kTolerance = 1e-9;

struct Case {
  const char* name;
  const char* urdf_file;
  std::shared_ptr<const Model> (*model)();
};

class MujocoCrosscheck : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    model_ = GetParam().model();
    mujoco_ = std::make_unique<MujocoUrdfModel>(readModelFile(GetParam().urdf_file), *model_,
                                                ::testing::TempDir());
  }
  std::shared_ptr<const Model> model_;
  std::unique_ptr<MujocoUrdfModel> mujoco_;
};

// Same coordinates, joint kinds, mass and gravity, and nothing MuJoCo would add to H or the bias.
TEST_P(MujocoCrosscheck, ModelsCorrespond) {
  const Model& model = *model_;
  const mjModel* m = mujoco_->m();
  ASSERT_EQ(m->nv, model.nq);
  ASSERT_EQ(m->nq, model.nq);
  EXPECT_EQ(m->nu, 0);
  EXPECT_EQ(m->neq, 0);
  for (int i = 0; i < model.nq; ++i) {
    const Body& body = model.bodies[model.body_of_coordinate[i]];
    const int j = mujoco_->jointOfCoordinate()[i];
    EXPECT_EQ(m->jnt_type[j], body.joint_type == JointType::kRevolute ? mjJNT_HINGE : mjJNT_SLIDE)
        << model.coordinate_names[i];
    const int dof = mujoco_->dofOfCoordinate()[i];
    EXPECT_EQ(m->dof_armature[dof], 0.0) << model.coordinate_names[i];
    EXPECT_EQ(m->dof_damping[dof], 0.0) << model.coordinate_names[i];
    EXPECT_EQ(m->jnt_stiffness[j], 0.0) << model.coordinate_names[i];
  }
  EXPECT_NEAR(m->body_subtreemass[0], model.total_mass, 1e-12 * model.total_mass);
  // The virtual base links are massless (their placeholder mass zeroed, subtree masses redone).
  for (int b = 1; b < m->nbody; ++b) {
    const char* mj_name = mj_id2name(m, mjOBJ_BODY, b);
    const std::string name = mj_name ? mj_name : "";
    if (name.rfind("gaitopt_", 0) != 0) continue;
    EXPECT_EQ(m->body_mass[b], 0.0) << name;
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m->body_inertia[3 * b + k], 0.0) << name;
    for (int c = b + 1; c < m->nbody; ++c) {
      if (m->body_parentid[c] == b) {
        EXPECT_EQ(m->body_subtreemass[b], m->body_subtreemass[c]) << name;
      }
    }
  }
  for (int k = 0; k < 3; ++k) EXPECT_EQ(m->opt.gravity[k], model.gravity_W(k));
}

TEST_P(MujocoCrosscheck, InertiaMatrixAndBiasAgree) {
  const Model& model = *model_;
  Workspace ws(model);
  std::mt19937 rng(20240611);
  double worst_H = 0.0, worst_bias = 0.0;
  for (int s = 0; s < kStates; ++s) {
    const Eigen::VectorXd x = randomCoordinates(model, rng);
    const Eigen::VectorXd xd = randomVelocities(model, rng);
    mujoco_->setState(x, xd);
    mj_forward(mujoco_->m(), mujoco_->d());

    const Eigen::MatrixXd H = crba(model, ws, x);
    const Eigen::MatrixXd H_mj = mujoco_->inertiaMatrix();
    const double e_H = relativeError(H, H_mj);
    EXPECT_LT(e_H, kTolerance) << "state " << s << "\nours:\n" << H << "\nMuJoCo:\n" << H_mj;

    const Eigen::VectorXd bias = nonLinearEffects(model, ws, x, xd);
    const Eigen::VectorXd bias_mj = mujoco_->bias();
    const double e_bias = relativeError(bias, bias_mj);
    EXPECT_LT(e_bias, kTolerance) << "state " << s << "\nours:   " << bias.transpose()
                                  << "\nMuJoCo: " << bias_mj.transpose();
    worst_H = std::max(worst_H, e_H);
    worst_bias = std::max(worst_bias, e_bias);
  }
  RecordProperty("worst_relative_error_H", std::to_string(worst_H));
  RecordProperty("worst_relative_error_bias", std::to_string(worst_bias));
  std::cout << GetParam().name << ": worst relative error over " << kStates << " states: H "
            << worst_H << ", bias " << worst_bias << "\n";
}

// Flight accelerations H^-1 (S^T n - C xd - g) against mj_forward's unconstrained qacc with the
// joint torques as applied generalized forces: checks the torques act on the same coordinates.
TEST_P(MujocoCrosscheck, FlightAccelerationsAgree) {
  const Model& model = *model_;
  Workspace ws(model);
  FlightDynamics flight(model);
  std::mt19937 rng(7);
  for (int s = 0; s < kStates; ++s) {
    const Eigen::VectorXd x = randomCoordinates(model, rng);
    const Eigen::VectorXd xd = randomVelocities(model, rng);
    const Eigen::VectorXd n = randomVector(model.n_actuated, 50.0, rng);
    mujoco_->setState(x, xd);
    mujoco_->setJointTorques(n, model);
    mj_forward(mujoco_->m(), mujoco_->d());
    EXPECT_TRUE(flightForwardDynamics(model, ws, x, xd, n, flight));
    const Eigen::VectorXd xdd_mj = mujoco_->acceleration();
    EXPECT_LT(relativeError(flight.xdd, xdd_mj), kTolerance)
        << "state " << s << "\nours:   " << flight.xdd.transpose()
        << "\nMuJoCo: " << xdd_mj.transpose();
  }
}

// The comparison sees sign conventions: MuJoCo with one knee axis flipped must disagree.
TEST(MujocoCrosscheckControl, FlippedJointAxisIsDetected) {
  const Model& model = *fiveLinkRunner();
  std::string urdf = readModelFile("five_link_runner.urdf");
  const std::string axis = "<axis xyz=\"0 1 0\"/>";
  const std::size_t at = urdf.find(axis, urdf.find("name=\"left_knee\""));
  ASSERT_NE(at, std::string::npos);
  urdf.replace(at, axis.size(), "<axis xyz=\"0 -1 0\"/>");
  MujocoUrdfModel flipped(urdf, model, ::testing::TempDir());
  Workspace ws(model);
  std::mt19937 rng(3);
  const Eigen::VectorXd x = randomCoordinates(model, rng);
  const Eigen::VectorXd xd = randomVelocities(model, rng);
  flipped.setState(x, xd);
  mj_forward(flipped.m(), flipped.d());
  EXPECT_GT(relativeError(crba(model, ws, x), flipped.inertiaMatrix()), 1e-3);
  EXPECT_GT(relativeError(nonLinearEffects(model, ws, x, xd), flipped.bias()), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(
    BundledModels, MujocoCrosscheck,
    ::testing::Values(Case{"FiveLinkRunner", "five_link_runner.urdf", &fiveLinkRunner},
                      Case{"Biped12", "biped12.urdf", &biped12}),
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace gaitopt::testing
