#include "api/step_poses.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/model/urdf_parser.hpp"

namespace gaitopt::api {
namespace {

using nlohmann::json;

const ModelCatalog& catalog() {
  static const ModelCatalog c = ModelCatalog::load(GAITOPT_MODELS_DIR);
  return c;
}

GaitJob fiveLinkJob() {
  return parseJob(R"({"model": {"bundled": "five_link_runner"},
                      "gait": {"stride": 0.5, "period": 0.5}})",
                  catalog());
}

// A result reduced to what the poses read: the gait and two configurations of the five-link
// runner (left_hip left_knee right_hip right_knee base_pitch base_x base_z): standing straight
// with the hips 0.6 m up, then at x = 1 m with the left thigh swung back to horizontal.
json twoSampleResult() {
  const double half_pi = std::acos(0.0);
  return {
      {"gait", {{"stride", 0.5}, {"period", 0.5}, {"support_ratio", 0.6}, {"stance", "left"}}},
      {"trajectory",
       {{"t", {0.0, 0.5}},
        {"phase", {"support", "flight"}},
        {"q", {{0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.6}, {half_pi, 0.0, 0.0, 0.0, 0.0, 1.0, 0.6}}}}}};
}

void expectPoint(const json& p, double x, double y, double z) {
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR(p[0].get<double>(), x, 1e-6);
  EXPECT_NEAR(p[1].get<double>(), y, 1e-6);
  EXPECT_NEAR(p[2].get<double>(), z, 1e-6);
}

TEST(StepPoses, BodiesAreTheUrdfLinksWithTheirParentsAndLegs) {
  const json poses = json::parse(stepPosesJson(fiveLinkJob(), twoSampleResult().dump()));
  EXPECT_EQ(poses["base"], "planar");
  const json& bodies = poses["bodies"];
  ASSERT_EQ(bodies.size(), 5u);  // the base's virtual bodies are left out
  const char* links[] = {"torso", "left_thigh", "left_shin", "right_thigh", "right_shin"};
  const int parents[] = {-1, 0, 1, 0, 3};
  const char* legs[] = {"", "left", "left", "right", "right"};
  for (int b = 0; b < 5; ++b) {
    EXPECT_EQ(bodies[b]["link"], links[b]);
    EXPECT_EQ(bodies[b]["parent"], parents[b]);
    EXPECT_EQ(bodies[b]["leg"], legs[b]);
  }
  EXPECT_EQ(poses["feet"]["left"]["body"], 2);
  EXPECT_EQ(poses["feet"]["right"]["body"], 4);
}

TEST(StepPoses, PositionsAreTheForwardKinematicsOfEachSample) {
  const json poses = json::parse(stepPosesJson(fiveLinkJob(), twoSampleResult().dump()));
  // Standing: hips at 0.6 m, knees at 0.3 m, feet on the ground; the torso's centre of mass
  // 0.3 m above its origin (models/five_link_runner.urdf).
  expectPoint(poses["origins"][0][0], 0.0, 0.0, 0.6);
  expectPoint(poses["origins"][0][2], 0.0, 0.0, 0.3);
  expectPoint(poses["coms"][0][0], 0.0, 0.0, 0.9);
  expectPoint(poses["coms"][0][1], 0.0, 0.0, 0.45);
  expectPoint(poses["feet"]["left"]["positions"][0], 0.0, 0.0, 0.0);
  expectPoint(poses["feet"]["right"]["positions"][0], 0.0, 0.0, 0.0);
  // A positive hip angle swings the thigh backward (-x): the left leg is horizontal behind.
  expectPoint(poses["origins"][1][2], 0.7, 0.0, 0.6);
  expectPoint(poses["feet"]["left"]["positions"][1], 0.4, 0.0, 0.6);
  expectPoint(poses["feet"]["right"]["positions"][1], 1.0, 0.0, 0.0);
  EXPECT_EQ(poses["t"], json({0.0, 0.5}));
  EXPECT_EQ(poses["phase"], json({"support", "flight"}));
}

TEST(StepPoses, GaitIsCopiedWithALateralOffsetOfZeroWhenTheResultHasNone) {
  json result = twoSampleResult();
  json poses = json::parse(stepPosesJson(fiveLinkJob(), result.dump()));
  EXPECT_EQ(poses["gait"]["stride"], 0.5);
  EXPECT_EQ(poses["gait"]["stance"], "left");
  EXPECT_EQ(poses["gait"]["lateral_offset"], 0.0);
  result["gait"]["lateral_offset"] = 0.2;
  poses = json::parse(stepPosesJson(fiveLinkJob(), result.dump()));
  EXPECT_EQ(poses["gait"]["lateral_offset"], 0.2);
}

TEST(StepPoses, AConfigurationOfTheWrongSizeIsAnInvalidResultNamingTheSample) {
  json result = twoSampleResult();
  result["trajectory"]["q"][1] = {0.0, 0.0};
  try {
    stepPosesJson(fiveLinkJob(), result.dump());
    FAIL() << "no error";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.code(), "invalid_result");
    EXPECT_EQ(e.field(), "trajectory.q[1]");
  }
  result = twoSampleResult();
  result["trajectory"].erase("phase");
  EXPECT_THROW(stepPosesJson(fiveLinkJob(), result.dump()), ApiError);
}

// The five-link runner on a free base (base_yaw, base_pitch, base_roll, base_x, base_y, base_z):
// six virtual bodies instead of three, and positions off the x-z plane.
TEST(StepPoses, AFreeBaseModelGivesTheSameBodiesAtTheirPlaceInThreeDimensions) {
  std::ifstream file(std::string(GAITOPT_MODELS_DIR) + "/five_link_runner.urdf");
  std::stringstream urdf;
  urdf << file.rdbuf();
  ModelOptions options;
  options.base = FloatingBase::kFree;
  options.contacts = {{"left_foot", "left_shin", {0.0, 0.0, -0.3}},
                      {"right_foot", "right_shin", {0.0, 0.0, -0.3}}};
  const auto model = parseUrdf(urdf.str(), options);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model->nq);
  q(model->requireCoordinateIndex("base_y")) = 0.1;
  q(model->requireCoordinateIndex("base_z")) = 0.6;
  q(model->requireCoordinateIndex("base_yaw")) = std::acos(0.0);  // facing +y
  q(model->requireCoordinateIndex("left_hip")) = std::acos(0.0);  // thigh back: towards -y
  const StepPoses poses = computeStepPoses(*model, {q});
  ASSERT_EQ(poses.bodies.size(), 5u);
  EXPECT_EQ(poses.bodies[0].link, "torso");
  EXPECT_EQ(poses.bodies[0].parent, -1);
  EXPECT_EQ(poses.bodies[2].parent, 1);
  EXPECT_EQ(poses.left_foot_body, 2);
  EXPECT_TRUE(poses.origins[0][0].isApprox(Eigen::Vector3d(0.0, 0.1, 0.6)));
  EXPECT_TRUE(poses.left_foot[0].isApprox(Eigen::Vector3d(0.0, -0.5, 0.6)));
  EXPECT_TRUE(poses.right_foot[0].isApprox(Eigen::Vector3d(0.0, 0.1, 0.0)));
}

}  // namespace
}  // namespace gaitopt::api
