#include "api/dds/trajectory_samples.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "api/gait_job.hpp"
#include "api/result_json.hpp"
#include "core/result/step_sampler.hpp"

namespace gaitopt::api {
namespace {

using nlohmann::json;

// The result JSON of a real step: the five-link job's default guess, sampled (not solved).
const std::string& resultJson() {
  static const std::string text = [] {
    const auto catalog = ModelCatalog::load(GAITOPT_MODELS_DIR);
    const GaitJob job = parseJob(R"({"model": {"bundled": "five_link_runner"},
                                     "gait": {"stride": 0.5, "period": 0.5}})",
                                 catalog);
    const GaitProblem& problem = job.problem;
    const GaitSolution& guess = job.start;
    StepSamplerOptions o;
    o.samples = 300;
    const StepResult step = sampleStep(problem, guess, o);
    return writeResultJson(job, step, GaitSolverSummary{}, guess);
  }();
  return text;
}

TEST(TrajectorySamples, GaitTrajectoryHoldsTheResultsDoublesExactly) {
  const json r = json::parse(resultJson());
  const gaitopt::GaitTrajectory g = trajectorySamples("j0123456789abcdef", resultJson(), 0.0).gait;
  EXPECT_EQ(g.job_id(), "j0123456789abcdef");
  EXPECT_EQ(g.model_name(), r["model"]["name"]);
  EXPECT_EQ(g.coordinate_names(), r["model"]["coordinates"].get<std::vector<std::string>>());
  EXPECT_EQ(g.actuated_joint_names(), r["model"]["actuated"].get<std::vector<std::string>>());
  EXPECT_EQ(g.stride(), r["gait"]["stride"].get<double>());
  EXPECT_EQ(g.support_ratio(), r["gait"]["support_ratio"].get<double>());
  ASSERT_EQ(g.mirror().size(), 2u);  // each pair once
  EXPECT_EQ(g.mirror()[0].left(), "left_hip");
  EXPECT_EQ(g.mirror()[0].right(), "right_hip");
  const json& tr = r["trajectory"];
  ASSERT_EQ(g.samples().size(), tr["t"].size());
  for (std::size_t i = 0; i < g.samples().size(); ++i) {
    const gaitopt::TrajectorySample& s = g.samples()[i];
    EXPECT_EQ(s.t(), tr["t"][i].get<double>());
    EXPECT_EQ(s.phase() == gaitopt::FLIGHT, tr["phase"][i] == "flight");
    EXPECT_EQ(s.q(), tr["q"][i].get<std::vector<double>>());
    EXPECT_EQ(s.qdd(), tr["qdd"][i].get<std::vector<double>>());
    EXPECT_EQ(s.tau(), tr["tau"][i].get<std::vector<double>>());
    EXPECT_EQ(s.grf().empty(), tr["grf"][i].is_null());
  }
  EXPECT_EQ(g.impact().post_qd(), r["impact"]["post_qd"].get<std::vector<double>>());
  EXPECT_EQ(g.metrics().energy_J(), r["metrics"]["energy_J"].get<double>());
  ASSERT_EQ(g.metrics().joints().size(), 4u);
  EXPECT_EQ(g.metrics().joints()[3].peak_torque(),
            r["metrics"]["joints"][3]["peak_torque"].get<double>());
  EXPECT_EQ(g.result_json(), resultJson());
}

TEST(TrajectorySamples, JointTrajectoryIsTheActuatedJointsWithStrictlyIncreasingTime) {
  const json r = json::parse(resultJson());
  const auto jt = trajectorySamples("j", resultJson(), 1765751234.25).joint;
  EXPECT_EQ(jt.header().stamp().sec(), 1765751234);
  EXPECT_EQ(jt.header().stamp().nanosec(), 250000000u);
  EXPECT_EQ(jt.header().frame_id(), r["model"]["base_link"]);
  EXPECT_EQ(jt.joint_names(), r["model"]["actuated"].get<std::vector<std::string>>());
  const json& tr = r["trajectory"];
  ASSERT_EQ(jt.points().size(), tr["t"].size() - 1);  // take-off sent once
  double last = -1.0;
  for (const auto& p : jt.points()) {
    const double t = p.time_from_start().sec() + 1e-9 * p.time_from_start().nanosec();
    EXPECT_GT(t, last);
    last = t;
    ASSERT_EQ(p.positions().size(), 4u);
    ASSERT_EQ(p.effort().size(), 4u);
  }
  EXPECT_NEAR(last, r["gait"]["period"].get<double>(), 1e-9);
  // The first point is the first sample: q, qd, qdd of the actuated joints and tau.
  for (int j = 0; j < 4; ++j) {
    EXPECT_EQ(jt.points()[0].positions()[j], tr["q"][0][j].get<double>());
    EXPECT_EQ(jt.points()[0].velocities()[j], tr["qd"][0][j].get<double>());
    EXPECT_EQ(jt.points()[0].accelerations()[j], tr["qdd"][0][j].get<double>());
    EXPECT_EQ(jt.points()[0].effort()[j], tr["tau"][0][j].get<double>());
  }
  EXPECT_THROW(trajectorySamples("j", "{}", 0.0), ApiError);
  EXPECT_THROW(trajectorySamples("j", "[1, 2]", 0.0), ApiError);
  EXPECT_THROW(trajectorySamples("j", R"({"model": {}, "trajectory": {}})", 0.0), ApiError);
}

}  // namespace
}  // namespace gaitopt::api
