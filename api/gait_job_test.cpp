#include "api/gait_job.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <regex>

namespace gaitopt::api {
namespace {

using nlohmann::json;

const ModelCatalog& catalog() {
  static const ModelCatalog c = ModelCatalog::load(GAITOPT_MODELS_DIR);
  return c;
}

// An array of joint-name pairs (a braced list of two-string lists would make a JSON object).
json pairs(std::vector<std::vector<std::string>> p) { return json(p); }

std::string fiveLinkUrdf() { return readTextFile(GAITOPT_MODELS_DIR "/five_link_runner.urdf"); }

json bundledJob() {
  return json::parse(R"({"model": {"bundled": "five_link_runner"},
                         "gait": {"stride": 0.5, "period": 0.5}})");
}

// The five-link runner given inline, as a user with their own URDF would.
json inlineJob() {
  json job = bundledJob();
  job["model"] = {{"urdf", fiveLinkUrdf()},
                  {"contacts",
                   {{"left", {{"link", "left_shin"}, {"point", {0.0, 0.0, -0.3}}}},
                    {"right", {{"link", "right_shin"}, {"point", {0.0, 0.0, -0.3}}}}}},
                  {"mirror", pairs({{"left_hip", "right_hip"}, {"left_knee", "right_knee"}})}};
  return job;
}

// The job must fail with an ApiError about `field`, whose message starts with the field.
void expectError(const json& job, const std::string& field, const std::string& code = "",
                 const std::string& message_part = "") {
  SCOPED_TRACE("expected field " + field);
  try {
    parseJob(job.dump(), catalog());
    ADD_FAILURE() << "no error";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(field + ": ", 0), 0u) << e.what();
    if (!code.empty()) {
      EXPECT_EQ(e.code(), code) << e.what();
    }
    if (!message_part.empty()) {
      EXPECT_NE(std::string(e.what()).find(message_part), std::string::npos) << e.what();
    }
  }
}

TEST(GaitJob, BundledJobTakesTheCatalogsFeetAndMirrorAndTheDefaults) {
  const GaitJob job = parseJob(bundledJob().dump(), catalog());
  EXPECT_EQ(job.model.bundled, "five_link_runner");
  EXPECT_NE(job.model.urdf.find("<robot name=\"five_link_runner\">"), std::string::npos);
  EXPECT_EQ(job.model.model->n_actuated, 4);
  EXPECT_EQ(job.model.left.link, "left_shin");
  EXPECT_EQ(job.model.right.link, "right_shin");
  ASSERT_EQ(job.model.mirror.size(), 2u);
  EXPECT_EQ(job.problem.stride, 0.5);
  EXPECT_EQ(job.problem.period, 0.5);
  EXPECT_EQ(job.stance, "left");
  EXPECT_EQ(job.problem.stance, job.model.model->contactIndex("left_foot"));
  EXPECT_EQ(job.problem.landing, job.model.model->contactIndex("right_foot"));
  EXPECT_EQ(job.sampler.samples, 500);
  EXPECT_FALSE(job.solver.warm_start);
  const GaitSolverOptions defaults;
  EXPECT_EQ(job.solver.nodes, defaults.nodes);
  EXPECT_EQ(job.solver.cost.type, CostType::kNetWork);
  EXPECT_EQ(job.solver.minimizer, defaults.minimizer);
  EXPECT_FALSE(job.solver.physical.any());

  const GaitProblem& p = job.problem;
  EXPECT_EQ(job.start.z0p.size(), p.nz0());
  EXPECT_EQ(job.start.V.rows(), job.solver.nodes);
  EXPECT_EQ(job.start.z0p(p.nz0() - 1), 0.7);
}

TEST(GaitJob, EveryOptionIsRead) {
  json j = bundledJob();
  j["gait"]["stance"] = "right";
  j["cost"] = {{"type", "positive_work"}, {"smoothing_W", 2.5}};
  j["solver"] = {{"nodes", 16},
                 {"minimizer", "cg"},
                 {"torque_weight", 1e-3},
                 {"control_scale", 100.0},
                 {"continuity_tolerance", 1e-7},
                 {"gradient_tolerance", 1e-4},
                 {"function_tolerance", 1e-9},
                 {"max_iterations", 50},
                 {"max_time_seconds", 30.0},
                 {"max_corrections", 5},
                 {"integration_tolerance", 1e-11},
                 {"cost_tolerance", 1e-8},
                 {"adjoint_tolerance", 1e-9},
                 {"threads", 2},
                 {"restoration",
                  {{"max_iterations", 70},
                   {"tolerance", 1e-9},
                   {"initial_damping", 0.1},
                   {"max_time_seconds", 20.0},
                   {"velocity_row_scale_s", 0.05}}}};
  j["constraints"] = {
      {"normal_force", true},  {"friction", true},         {"foot_clearance", true},
      {"torque_limits", true}, {"velocity_limits", false}, {"friction_coefficient", 0.8},
      {"weight", 50.0}};
  j["samples"] = 1000;
  j["initial_guess"] = {{"support_ratio", 0.6}};
  const GaitJob job = parseJob(j.dump(), catalog());
  EXPECT_EQ(job.stance, "right");
  EXPECT_EQ(job.problem.stance, job.model.model->contactIndex("right_foot"));
  EXPECT_EQ(job.solver.cost.type, CostType::kPositiveWork);
  EXPECT_EQ(job.solver.cost.smoothing_W, 2.5);
  EXPECT_EQ(job.solver.nodes, 16);
  EXPECT_EQ(job.solver.minimizer, MinimizerType::kConjugateGradient);
  EXPECT_EQ(job.solver.torque_weight, 1e-3);
  EXPECT_EQ(job.solver.control_scale, 100.0);
  EXPECT_EQ(job.solver.continuity_tolerance, 1e-7);
  EXPECT_EQ(job.solver.gradient_tolerance, 1e-4);
  EXPECT_EQ(job.solver.function_tolerance, 1e-9);
  EXPECT_EQ(job.solver.max_iterations, 50);
  EXPECT_EQ(job.solver.max_time_seconds, 30.0);
  EXPECT_EQ(job.solver.max_corrections, 5);
  EXPECT_EQ(job.solver.integration_tolerance, 1e-11);
  EXPECT_EQ(job.solver.cost_tolerance, 1e-8);
  EXPECT_EQ(job.solver.adjoint_tolerance, 1e-9);
  EXPECT_EQ(job.threads, 2);
  EXPECT_EQ(job.solver.restoration.max_iterations, 70);
  EXPECT_EQ(job.solver.restoration.tolerance, 1e-9);
  EXPECT_EQ(job.solver.restoration.initial_damping, 0.1);
  EXPECT_EQ(job.solver.restoration.max_time_seconds, 20.0);
  EXPECT_EQ(job.solver.restoration.velocity_row_scale_s, 0.05);
  EXPECT_TRUE(job.solver.physical.normal_force);
  EXPECT_TRUE(job.solver.physical.friction);
  EXPECT_TRUE(job.solver.physical.foot_clearance);
  EXPECT_TRUE(job.solver.physical.torque_limits);
  EXPECT_FALSE(job.solver.physical.velocity_limits);
  EXPECT_EQ(job.solver.physical.friction_coefficient, 0.8);
  EXPECT_EQ(job.solver.physical.weight, 50.0);
  EXPECT_EQ(job.sampler.samples, 1000);
  EXPECT_EQ(job.start.z0p(job.problem.nz0() - 1), 0.6);  // the default guess at that ratio
}

TEST(GaitJob, InlineUrdfJobParsesAndMatchesTheBundledOne) {
  const GaitJob job = parseJob(inlineJob().dump(), catalog());
  const GaitJob bundled = parseJob(bundledJob().dump(), catalog());
  EXPECT_TRUE(job.model.bundled.empty());
  EXPECT_EQ(job.model.model->coordinate_names, bundled.model.model->coordinate_names);
  EXPECT_EQ(job.model.mirror, bundled.model.mirror);
  EXPECT_EQ(job.model.left.name, "left_foot");
  EXPECT_EQ(job.model.right.point_L, Eigen::Vector3d(0.0, 0.0, -0.3));
  const GaitProblem &a = job.problem, &b = bundled.problem;
  EXPECT_EQ(a.mirror, b.mirror);
  EXPECT_EQ(a.nz0(), b.nz0());
}

TEST(GaitJob, MirrorPairsMayBeReversedOrRepeatedInReverse) {
  json j = inlineJob();
  // Both directions, as a result's model lists them, and a pair given right-first.
  j["model"]["mirror"] = pairs({{"right_hip", "left_hip"},
                                {"left_knee", "right_knee"},
                                {"left_hip", "right_hip"},
                                {"right_knee", "left_knee"}});
  const GaitJob job = parseJob(j.dump(), catalog());
  ASSERT_EQ(job.model.mirror.size(), 2u);
  EXPECT_EQ(job.model.mirror[0], std::make_pair(std::string("left_hip"), std::string("right_hip")));
  EXPECT_EQ(job.model.mirror[1],
            std::make_pair(std::string("left_knee"), std::string("right_knee")));
}

TEST(GaitJob, OptionalModelChecksAcceptTheTruthAndNameAMismatch) {
  json j = inlineJob();
  j["model"]["base"] = "planar";
  j["model"]["base_link"] = "torso";
  j["model"]["name"] = "five_link_runner";
  j["model"]["gravity"] = {0.0, 0.0, -9.81};
  j["model"]["coordinates"] = {"left_hip",   "left_knee", "right_hip", "right_knee",
                               "base_pitch", "base_x",    "base_z"};
  j["model"]["actuated"] = {"left_hip", "left_knee", "right_hip", "right_knee"};
  EXPECT_NO_THROW(parseJob(j.dump(), catalog()));
  json k = j;
  k["model"]["base_link"] = "pelvis";
  expectError(k, "model.base_link", "invalid_model", "'torso'");
  k = j;
  k["model"]["coordinates"] = {"left_hip"};
  expectError(k, "model.coordinates", "invalid_model");
  k = j;
  k["model"]["actuated"] = {"right_hip", "right_knee", "left_hip", "left_knee"};
  expectError(k, "model.actuated", "invalid_model");
  k = j;
  k["model"]["name"] = "other";
  expectError(k, "model.name", "invalid_model");
  k = j;
  k["model"]["gravity"] = {0.0, 1.0, -9.81};  // out of the plane of a planar base
  expectError(k, "model.gravity", "invalid_model");
  k = j;
  k["model"]["base"] = "free";  // the coordinates given are the planar base's
  expectError(k, "model.coordinates", "invalid_model", "base_yaw");
  k["model"].erase("coordinates");
  EXPECT_NO_THROW(parseJob(k.dump(), catalog()));  // the planar runner on a free base
  k["model"]["base"] = "fixed";
  expectError(k, "model.base", "invalid_job", "\"planar\" or \"free\"");
}

TEST(GaitJob, NonPositiveStrideOrPeriodIsRejected) {
  for (double bad : {0.0, -0.5}) {
    json j = bundledJob();
    j["gait"]["stride"] = bad;
    expectError(j, "gait.stride", "invalid_job", "must be in (0, 10]");
    j = bundledJob();
    j["gait"]["period"] = bad;
    expectError(j, "gait.period", "invalid_job", "must be in [0.01, 10]");
  }
  json j = bundledJob();
  j["gait"].erase("stride");
  expectError(j, "gait.stride", "invalid_job", "missing");
  j = bundledJob();
  j["gait"]["stance"] = "middle";
  expectError(j, "gait.stance");
  j = bundledJob();
  j.erase("gait");
  expectError(j, "gait", "invalid_job", "missing");
}

TEST(GaitJob, HeldSupportRatioIsReadCheckedAndStartsTheGuess) {
  json j = bundledJob();
  EXPECT_FALSE(parseJob(j.dump(), catalog()).solver.fixed_support_ratio);  // optimised
  j["gait"]["support_ratio"] = 0.55;
  const GaitJob job = parseJob(j.dump(), catalog());
  EXPECT_EQ(job.solver.fixed_support_ratio, 0.55);
  EXPECT_EQ(job.start.z0p(job.problem.nz0() - 1), 0.55);
  for (double bad : {0.0, 1.0, -0.2, 1.3}) {
    j["gait"]["support_ratio"] = bad;
    expectError(j, "gait.support_ratio", "invalid_job", "(0, 1)");
  }
}

TEST(GaitJob, UnknownContactLinkIsNamed) {
  json j = inlineJob();
  j["model"]["contacts"]["left"]["link"] = "foo";
  expectError(j, "model.contacts.left.link", "invalid_model", "unknown link 'foo'");
  j = inlineJob();
  j["model"]["contacts"]["right"]["link"] = "left_shin";
  expectError(j, "model.contacts", "invalid_model", "two legs");
  j = inlineJob();
  j["model"]["contacts"]["right"]["point"] = {0.0, -0.3};
  expectError(j, "model.contacts.right.point", "invalid_job", "3 entries");
  j = inlineJob();
  j["model"]["contacts"].erase("right");
  expectError(j, "model.contacts.right", "invalid_job", "missing");
}

TEST(GaitJob, MirrorThatIsNotAOneToOneSwapOfTheLegsIsRejected) {
  json j = inlineJob();
  j["model"]["mirror"] = pairs({{"left_hip", "right_hip"}, {"left_hip", "right_knee"}});
  expectError(j, "model.mirror", "invalid_model", "not a one-to-one map of the actuated joints");
  j["model"]["mirror"] = pairs({{"left_hip", "right_hip"}, {"right_hip", "left_knee"}});
  expectError(j, "model.mirror", "invalid_model", "not a one-to-one map of the actuated joints");
  j["model"]["mirror"] = pairs({{"left_hip", "right_knee"}, {"left_knee", "right_hip"}});
  expectError(j, "model.mirror", "invalid_model", "not a mirror of the legs");
  j["model"]["mirror"] = pairs({{"left_hip", "right_hip"}});  // knees unpaired
  expectError(j, "model.mirror", "invalid_model", "'left_knee' (leg of 'left_foot') is in no pair");
  j["model"]["mirror"] = pairs({{"left_hip", "right_hip"}, {"left_knee", "right_ankle"}});
  expectError(j, "model.mirror[1][1]", "invalid_model", "unknown joint 'right_ankle'");
  j["model"]["mirror"] = pairs({{"left_hip", "right_hip"}, {"base_pitch", "right_knee"}});
  expectError(j, "model.mirror[1][0]", "invalid_model", "not an actuated joint");
  j["model"]["mirror"] = pairs({{"left_hip", "left_hip"}});
  expectError(j, "model.mirror[0]", "invalid_model", "to itself");
  j["model"]["mirror"] = pairs({{"left_hip", "right_hip", "left_knee"}});
  expectError(j, "model.mirror[0]", "invalid_job", "pair");
  j["model"]["mirror"] =
      json::array({json::array({"left_hip", "right_hip"}), json::array({"left_knee", 3})});
  expectError(j, "model.mirror[1][1]", "invalid_job", "must be a string");
  j["model"]["mirror"] = pairs({{"left_hip", "right_hip"}, {"left_knee", "right_knee"}});
  j["model"]["mirror"] = "left_hip=right_hip";
  expectError(j, "model.mirror", "invalid_job", "pairs");
  j["model"].erase("mirror");
  expectError(j, "model.mirror", "invalid_job", "missing");
}

TEST(GaitJob, ModelWithoutFloatingBaseIsRejected) {
  const std::string urdf = fiveLinkUrdf();
  const std::string robot = "<robot name=\"five_link_runner\">";
  const std::size_t at = urdf.find(robot) + robot.size();
  // The ROS convention for a fixed-base robot: a root link 'world' and a fixed joint to it.
  for (const char* joint : {"fixed", "revolute"}) {
    SCOPED_TRACE(joint);
    std::string fixed = urdf;
    fixed.insert(at,
                 std::string("\n  <link name=\"world\"/>\n  <joint name=\"world_joint\" type=\"") +
                     joint +
                     "\"><parent link=\"world\"/><child link=\"torso\"/><axis xyz=\"0 1 0\"/>"
                     "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>");
    json j = inlineJob();
    j["model"]["urdf"] = fixed;
    expectError(j, "model", "invalid_model", "no floating base");
  }
}

TEST(GaitJob, BadModelsAreNamed) {
  json j = inlineJob();
  j["model"]["urdf"] = "<robot name='x'><link name='a'/>";
  expectError(j, "model.urdf", "invalid_model");
  j["model"]["urdf"] = "   ";
  expectError(j, "model.urdf", "invalid_job", "empty");
  j = bundledJob();
  j["model"]["bundled"] = "quadruped";
  expectError(j, "model.bundled", "unknown_model", "five_link_runner");
  j["model"]["bundled"] = "biped12";
  EXPECT_NO_THROW(parseJob(j.dump(), catalog()));
  j["model"]["base"] = "planar";
  expectError(j, "model.base", "invalid_job", "'biped12' runs on \"free\", not \"planar\"");
  j = bundledJob();
  j["model"]["contacts"] = inlineJob()["model"]["contacts"];
  expectError(j, "model.contacts", "invalid_job", "not allowed with \"bundled\"");
  j = bundledJob();
  j["model"] = json::object();
  expectError(j, "model", "invalid_job", "\"bundled\"");
  j["model"] = "five_link_runner";
  expectError(j, "model", "invalid_job", "must be an object");
}

TEST(GaitJob, SolverOptionsOutOfRangeAreNamed) {
  for (int nodes : {1, 401}) {
    json j = bundledJob();
    j["solver"]["nodes"] = nodes;
    expectError(j, "solver.nodes", "invalid_job", "solver.nodes: must be in [2, 400]");
  }
  json j = bundledJob();
  j["solver"]["integration_tolerance"] = 0.1;
  expectError(j, "solver.integration_tolerance");
  j = bundledJob();
  j["solver"]["max_iterations"] = 0;
  expectError(j, "solver.max_iterations");
  j = bundledJob();
  j["solver"]["max_time_seconds"] = -1.0;
  expectError(j, "solver.max_time_seconds");
  for (int threads : {0, 3}) {
    j = bundledJob();
    j["solver"]["threads"] = threads;
    expectError(j, "solver.threads", "invalid_job", "solver.threads: must be 1 or 2");
  }
  j = bundledJob();
  j["solver"]["threads"] = 1.5;
  expectError(j, "solver.threads");
  EXPECT_EQ(parseJob(bundledJob().dump(), catalog()).threads, 1);
  j = bundledJob();
  j["solver"]["minimizer"] = "newton";
  expectError(j, "solver.minimizer", "invalid_job", "\"lbfgs\" or \"cg\"");
  j = bundledJob();
  j["solver"]["restoration"] = {{"tolerance", 0.0}};
  expectError(j, "solver.restoration.tolerance");
  j = bundledJob();
  j["solver"]["restoration"] = {{"initial_damping", 0.0}};
  expectError(j, "solver.restoration.initial_damping");
  j = bundledJob();
  j["cost"] = {{"type", "metabolic"}};
  expectError(j, "cost.type");
  j["cost"] = {{"type", "net_work"}, {"smoothing_W", 1.0}};
  expectError(j, "cost.smoothing_W", "invalid_job", "positive_work");
  j["cost"] = {{"type", "positive_work"}, {"smoothing_W", 0.0}};
  expectError(j, "cost.smoothing_W");
  j = bundledJob();
  j["constraints"] = {{"friction_coefficient", 0.0}};
  expectError(j, "constraints.friction_coefficient");
  j["constraints"] = {{"weight", -1.0}};
  expectError(j, "constraints.weight");
  j["constraints"] = {{"margin", 1.0}};
  expectError(j, "constraints.margin");
  j = bundledJob();
  for (int samples : {10, 100000}) {
    j["samples"] = samples;
    expectError(j, "samples");
  }
}

TEST(GaitJob, LimitConstraintWithoutAnyUrdfLimitIsRejected) {
  // Continuous joints give no effort or velocity limit.
  std::string urdf = std::regex_replace(fiveLinkUrdf(), std::regex("revolute"), "continuous");
  urdf = std::regex_replace(urdf, std::regex("<limit[^>]*/>"), "");
  json j = inlineJob();
  j["model"]["urdf"] = urdf;
  EXPECT_NO_THROW(parseJob(j.dump(), catalog()));
  j["constraints"] = {{"torque_limits", true}};
  expectError(j, "constraints.torque_limits", "invalid_job", "effort limit");
  j["constraints"] = {{"velocity_limits", true}};
  expectError(j, "constraints.velocity_limits", "invalid_job", "velocity limit");
}

TEST(GaitJob, UnknownKeysAreNamedWithTheNearestKnownKey) {
  json j = bundledJob();
  j["solver"] = {{"nodez", 10}};
  expectError(j, "solver.nodez", "invalid_job", "did you mean 'nodes'?");
  j = bundledJob();
  j["gaits"] = j["gait"];
  expectError(j, "gaits", "invalid_job", "unknown key");
  j = bundledJob();
  j["gait"]["strid"] = 0.5;
  expectError(j, "gait.strid", "invalid_job", "did you mean 'stride'?");
  j = inlineJob();
  j["model"]["contacts"]["left"]["lnk"] = "left_shin";
  expectError(j, "model.contacts.left.lnk", "invalid_job", "did you mean 'link'?");
  j = bundledJob();
  j["constraints"] = {{"normal_forces", true}};
  expectError(j, "constraints.normal_forces", "invalid_job", "did you mean 'normal_force'?");
  j = bundledJob();
  j["solver"]["restoration"] = {{"max_iter", 3}};
  expectError(j, "solver.restoration.max_iter", "invalid_job", "unknown key");
  j = bundledJob();
  j["initial_guess"] = {{"z0p", json::array()}, {"U", json::array()}};
  expectError(j, "initial_guess.U", "invalid_job", "did you mean 'V'?");
}

TEST(GaitJob, WrongTypesAreNamed) {
  json j = bundledJob();
  j["gait"]["stride"] = "0.5";
  expectError(j, "gait.stride", "invalid_job", "must be a number, got a string");
  j = bundledJob();
  j["solver"]["nodes"] = 10.5;
  expectError(j, "solver.nodes", "invalid_job", "must be an integer");
  j = bundledJob();
  j["solver"]["nodes"] = "10";
  expectError(j, "solver.nodes", "invalid_job", "must be an integer");
  j = bundledJob();
  j["samples"] = true;
  expectError(j, "samples", "invalid_job", "must be an integer, got a boolean");
  j = bundledJob();
  j["constraints"] = {{"friction", "yes"}};
  expectError(j, "constraints.friction", "invalid_job", "true or false");
  j = bundledJob();
  j["solver"] = json::array();
  expectError(j, "solver", "invalid_job", "must be an object, got an array");
  j = bundledJob();
  j["model"]["bundled"] = 5;
  expectError(j, "model.bundled", "invalid_job", "must be a string");
  j = bundledJob();
  j["gait"]["period"] = nullptr;
  expectError(j, "gait.period", "invalid_job", "got null");
  try {
    parseJob("{\"model\": ", catalog());
    ADD_FAILURE() << "no error";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.code(), "invalid_json");
  }
  try {
    parseJob("[1, 2]", catalog());
    ADD_FAILURE() << "no error";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.code(), "invalid_job");
    EXPECT_NE(std::string(e.what()).find("must be an object"), std::string::npos);
  }
}

TEST(GaitJob, InitialGuessIsCheckedAgainstTheModel) {
  const GaitJob plain = parseJob(bundledJob().dump(), catalog());
  const GaitSolution guess = defaultInitialGuess(plain.problem, 6);
  auto guessJson = [](const GaitSolution& s) {
    json V = json::array();
    for (Eigen::Index i = 0; i < s.V.rows(); ++i)
      V.push_back(std::vector<double>(s.V.row(i).begin(), s.V.row(i).end()));
    return json{
        {"z0p", std::vector<double>(s.z0p.begin(), s.z0p.end())}, {"V", V}, {"nodes", s.V.rows()}};
  };
  json j = bundledJob();
  j["initial_guess"] = guessJson(guess);
  const GaitJob job = parseJob(j.dump(), catalog());
  ASSERT_TRUE(job.solver.warm_start);
  EXPECT_EQ(job.start.z0p, guess.z0p);
  EXPECT_EQ(job.start.V, guess.V);  // as given: the solver resamples it to solver.nodes

  json k = j;
  k["initial_guess"]["z0p"].erase(0);
  expectError(k, "initial_guess.z0p", "invalid_job", "must have 13 entries");
  k = j;
  k["initial_guess"]["z0p"][12] = 1.0;  // alpha
  expectError(k, "initial_guess.z0p[12]", "invalid_job", "(0, 1)");
  k = j;
  k["initial_guess"]["V"][1].erase(0);
  expectError(k, "initial_guess.V[1]", "invalid_job", "must have 8 entries");
  k = j;
  for (json& row : k["initial_guess"]["V"]) row.erase(0);
  expectError(k, "initial_guess.V", "invalid_job", "must have 8 columns");
  k = j;
  k["initial_guess"]["V"] = json::array({k["initial_guess"]["V"][0]});
  k["initial_guess"].erase("nodes");
  expectError(k, "initial_guess.V", "invalid_job", ">= 2 rows");
  k = j;
  k["initial_guess"]["nodes"] = 7;
  expectError(k, "initial_guess.nodes");
  k = j;
  k["initial_guess"]["V"][2][3] = "x";
  expectError(k, "initial_guess.V[2][3]", "invalid_job", "must be a number");
  k = j;
  k["initial_guess"] = {{"support_ratio", 1.5}};
  expectError(k, "initial_guess.support_ratio", "invalid_job", "(0, 1)");
}

// The 3D biped given inline, as a user with their own humanoid URDF would.
json biped12Job() {
  json j = bundledJob();
  j["model"] = {{"urdf", readTextFile(GAITOPT_MODELS_DIR "/biped12.urdf")},
                {"base", "free"},
                {"contacts",
                 {{"left", {{"link", "left_foot"}, {"point", {0.0, 0.0, -0.05}}}},
                  {"right", {{"link", "right_foot"}, {"point", {0.0, 0.0, -0.05}}}}}},
                {"mirror", json::array()}};
  for (const char* joint :
       {"hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"})
    j["model"]["mirror"].push_back({std::string("left_") + joint, std::string("right_") + joint});
  return j;
}

TEST(GaitJob, FreeBaseJobsParseWithTheirLateralOffset) {
  const GaitJob inline_job = parseJob(biped12Job().dump(), catalog());
  EXPECT_EQ(inline_job.model.model->base, FloatingBase::kFree);
  EXPECT_NEAR(inline_job.problem.lateral_offset, -0.2, 1e-12);  // the right foot lands at y = -0.2
  json j = biped12Job();
  j["gait"]["stance"] = "right";
  EXPECT_NEAR(parseJob(j.dump(), catalog()).problem.lateral_offset, 0.2, 1e-12);
  j["gait"]["lateral_offset"] = 0.25;
  EXPECT_EQ(parseJob(j.dump(), catalog()).problem.lateral_offset, 0.25);
  const GaitJob bundled = parseJob(R"({"model": {"bundled": "biped12"},
                                       "gait": {"stride": 0.5, "period": 0.5}})",
                                   catalog());
  EXPECT_EQ(bundled.problem.mirror, inline_job.problem.mirror);
  EXPECT_TRUE(bundled.model.mirror_negate.empty());
  // The five-link runner on the free base: the feet in one plane, L = 0.
  json five = bundledJob();
  five["model"]["base"] = "free";
  const GaitJob planar_on_free = parseJob(five.dump(), catalog());
  EXPECT_EQ(planar_on_free.model.model->nq, 10);
  EXPECT_EQ(planar_on_free.problem.lateral_offset, 0.0);
}

// Bad 3D jobs, each answered with the field at fault and its code.
TEST(GaitJob, BadFreeBaseJobsNameTheirField) {
  struct Case {
    const char* what;
    std::function<void(json&)> edit;
    const char* field;
    const char* code;
    const char* message;
  };
  const std::string biped_urdf = readTextFile(GAITOPT_MODELS_DIR "/biped12.urdf");
  // The right thigh 2 kg heavier than the left: the mirror map names the right joints but the
  // robot is not its own mirror image.
  const std::string lopsided = std::regex_replace(
      biped_urdf,
      std::regex(
          "(<link name=\"right_thigh\">\\s*<inertial>\\s*<origin[^>]*/>\\s*)<mass value=\"8.0\"/>"),
      "$1<mass value=\"10.0\"/>");
  ASSERT_NE(lopsided, biped_urdf);
  const std::vector<Case> cases = {
      {"both feet on the left leg",
       [](json& j) { j["model"]["contacts"]["right"]["link"] = "left_shin"; }, "model.contacts",
       "invalid_model", "two legs"},
      {"a mirror map the dynamics do not mirror", [&](json& j) { j["model"]["urdf"] = lopsided; },
       "model.mirror", "invalid_model", "not a reflection of the model"},
      {"negating joints that the URDF already mirrors",
       [](json& j) {
         j["model"]["mirror_negate"] = {"left_hip_roll", "right_hip_roll"};
       },
       "model.mirror", "invalid_model", "not a reflection of the model"},
      {"a negated joint without its mirror joint",
       [](json& j) { j["model"]["mirror_negate"] = {"left_hip_roll"}; }, "model.mirror_negate",
       "invalid_model", "both joints of a pair"},
      {"an unknown negated joint", [](json& j) { j["model"]["mirror_negate"] = {"left_elbow"}; },
       "model.mirror_negate[0]", "invalid_model", "unknown joint 'left_elbow'"},
      {"a negated base coordinate", [](json& j) { j["model"]["mirror_negate"] = {"base_y"}; },
       "model.mirror_negate[0]", "invalid_model", "not an actuated joint"},
      {"a lateral offset beyond the legs' reach",
       [](json& j) { j["gait"]["lateral_offset"] = -5.0; }, "gait.lateral_offset", "invalid_job",
       "within the leg's length"},
      {"crossed legs", [](json& j) { j["gait"]["lateral_offset"] = 0.2; }, "gait.lateral_offset",
       "invalid_job", "legs crossed"},
      {"a lateral offset that is not a number",
       [](json& j) { j["gait"]["lateral_offset"] = "wide"; }, "gait.lateral_offset", "invalid_job",
       "must be a number"},
      {"an unknown base", [](json& j) { j["model"]["base"] = "wheeled"; }, "model.base",
       "invalid_job", "\"planar\" or \"free\""},
      {"a warm start at the Euler-angle singularity",
       [](json& j) {
         json z0p = json::array();
         for (int i = 0; i < 15 + 18; ++i) z0p.push_back(0.0);
         z0p[13] = 1.5;  // base_pitch
         z0p.push_back(0.7);
         json V = json::array({std::vector<double>(24, 0.0), std::vector<double>(24, 0.0)});
         j["initial_guess"] = {{"z0p", z0p}, {"V", V}};
       },
       "initial_guess.z0p[13]", "invalid_job", "singularity"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    json j = biped12Job();
    c.edit(j);
    expectError(j, c.field, c.code, c.message);
  }
  // A lateral offset on a planar base, and one that overflows a double (valid JSON beyond a
  // double: rejected as it is read, naming where it is).
  json j = bundledJob();
  j["gait"]["lateral_offset"] = 0.1;
  expectError(j, "gait.lateral_offset", "invalid_job", "free base only");
  std::string text = biped12Job().dump();
  text.insert(text.find("\"period\""), "\"lateral_offset\": 1e400, ");
  try {
    parseJob(text, catalog());
    ADD_FAILURE() << "no error for a lateral offset of 1e400";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.code(), "invalid_job") << e.what();
    EXPECT_EQ(e.field(), "gait.lateral_offset") << e.what();
    EXPECT_NE(std::string(e.what()).find("1e400"), std::string::npos) << e.what();
  }
}

// Text json.dump cannot write: the error names where in the document it is.
void expectTextError(const std::string& text, const std::string& field, const std::string& code,
                     const std::string& message_part) {
  SCOPED_TRACE(text.substr(0, 80));
  try {
    parseJob(text, catalog());
    ADD_FAILURE() << "no error";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_EQ(e.code(), code) << e.what();
    EXPECT_NE(std::string(e.what()).find(message_part), std::string::npos) << e.what();
  }
}

TEST(GaitJob, HostileJsonIsRefusedNamingWhereItIs) {
  const std::string job = bundledJob().dump();
  const auto with = [&](const std::string& old, const std::string& replacement) {
    std::string text = job;
    const std::size_t at = text.find(old);
    EXPECT_NE(at, std::string::npos) << old;
    return text.replace(at, old.size(), replacement);
  };
  expectTextError(with("\"gait\":{", "\"gait\":{\"stride\":1e400,"), "gait.stride", "invalid_job",
                  "beyond the range of a double");
  expectTextError(with("\"gait\":{", "\"gait\":{\"period\":1,\"period\":2,"), "gait.period",
                  "invalid_json", "appears twice");
  expectTextError(with("\"gait\":{", "\"samples\":[[1e400]],\"gait\":{"), "samples[0][0]",
                  "invalid_job", "beyond the range");
  expectTextError(with("\"bundled\":\"", "\"bundled\":\"\xff"), "model.bundled", "invalid_json",
                  "UTF-8");
  const std::string deep = std::string(40, '[') + std::string(40, ']');
  expectTextError(
      with("\"gait\":{", "\"samples\":" + deep + ",\"gait\":{"),
      "samples" +
          [] {
            std::string p;
            for (int i = 0; i < 31; ++i) p += "[0]";
            return p;
          }(),
      "invalid_json", "nests deeper than 32");
  // A key that is legitimately repeated in different objects is not a duplicate.
  EXPECT_NO_THROW(
      parseJob(with("\"gait\":{", "\"cost\":{\"type\":\"net_work\"},\"gait\":{"), catalog()));
}

TEST(GaitJob, ExamplesParse) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(GAITOPT_EXAMPLES_DIR)) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    ++count;
    EXPECT_NO_THROW(parseJob(readTextFile(entry.path().string()), catalog()));
  }
  EXPECT_GE(count, 2);

  const GaitJob reference =
      parseJob(readTextFile(GAITOPT_EXAMPLES_DIR "/five_link_running.json"), catalog());
  EXPECT_EQ(reference.model.bundled, "five_link_runner");
  EXPECT_EQ(reference.problem.stride, 0.5);
  EXPECT_EQ(reference.problem.period, 0.5);
  EXPECT_EQ(reference.solver.cost.type, CostType::kNetWork);
  EXPECT_FALSE(reference.solver.physical.any());

  const GaitJob physical =
      parseJob(readTextFile(GAITOPT_EXAMPLES_DIR "/five_link_running_physical.json"), catalog());
  EXPECT_EQ(physical.solver.cost.type, CostType::kPositiveWork);
  const PhysicalConstraints& c = physical.solver.physical;
  EXPECT_TRUE(c.normal_force && c.friction && c.foot_clearance && c.torque_limits &&
              c.velocity_limits);
}

}  // namespace
}  // namespace gaitopt::api
