#include "api/result_json.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "api/result_csv.hpp"

namespace gaitopt::api {
namespace {

using nlohmann::json;

const ModelCatalog& catalog() {
  static const ModelCatalog c = ModelCatalog::load(GAITOPT_MODELS_DIR);
  return c;
}

GaitJob fiveLinkJob() {
  return parseJob(R"({"model": {"bundled": "five_link_runner"},
                      "gait": {"stride": 0.5, "period": 0.5},
                      "cost": {"type": "positive_work"},
                      "constraints": {"normal_force": true}})",
                  catalog());
}

Eigen::VectorXd vec2(double a, double b) { return (Eigen::VectorXd(2) << a, b).finished(); }

// A small step made by hand: 4 support samples, then 3 flight samples (take-off twice).
StepResult handMadeStep(const Model& model) {
  StepResult r;
  r.stride = 0.5;
  r.period = 0.5;
  r.support_ratio = 0.6;
  r.takeoff_time = 0.3;
  const int nq = model.nq, na = model.n_actuated;
  const double times[] = {0.0, 0.1, 0.2, 0.3, 0.3, 0.4, 0.5};
  for (int k = 0; k < 7; ++k) {
    StepSample s;
    s.t = times[k];
    s.phase = k < 4 ? StepPhase::kSupport : StepPhase::kFlight;
    s.q = Eigen::VectorXd::LinSpaced(nq, 0.1 * k, 0.1 * k + 1.0);
    s.qd = Eigen::VectorXd::Constant(nq, -0.5 * k);
    s.qdd = Eigen::VectorXd::Constant(nq, 2.0);
    s.tau = Eigen::VectorXd::LinSpaced(na, -10.0, 10.0 + k);
    s.power = s.tau.cwiseProduct(s.qd.head(na));
    if (s.phase == StepPhase::kSupport) s.grf = vec2(10.0 * k, 588.0);
    r.samples.push_back(s);
  }
  r.impact.pre_qd = Eigen::VectorXd::Constant(nq, 1.0);
  r.impact.post_qd = Eigen::VectorXd::Constant(nq, 0.5);
  r.impact.impulse = vec2(-3.0, 40.0);
  r.impact.energy_loss_J = 12.5;
  r.metrics.energy_J = 12.5;
  r.metrics.mean_power_W = 25.0;
  r.metrics.cost_of_transport = 12.5 / (60 * 9.81 * 0.5);
  r.metrics.impact_loss_J = 12.5;
  r.metrics.abs_work_J = 80.0;
  for (int j = 0; j < na; ++j) {
    JointMetrics m;
    m.joint = model.coordinate_names[j];
    m.peak_velocity = 1.0 + j;
    m.peak_torque = 10.0 + j;
    m.peak_power_positive = 100.0 + j;
    m.peak_power_negative = -50.0 - j;
    m.mean_power = 3.0 + j;
    r.metrics.joints.push_back(m);
    r.metrics.left_right_mean.push_back(m);
  }
  r.validity.checks.push_back({"min_normal_force_N", 500.0, 0.1, 0.0, true, ""});
  r.validity.checks.push_back({"max_abs_joint_torque", 160.0, 0.2, 150.0, false, "left_knee"});
  return r;
}

GaitSolverSummary handMadeSummary() {
  GaitSolverSummary s;
  s.termination = SolverTermination::kIterationLimit;
  s.message = "max_iterations reached";
  s.nodes = 3;
  s.iterations = 2;
  s.restoration_iterations = 5;
  s.function_evaluations = 9;
  s.gradient_evaluations = 3;
  s.residual_evaluations = 7;
  s.jacobian_evaluations = 6;
  s.initial_residual = 2.0;
  s.final_residual = 1e-7;
  s.final_energy = 12.5;
  s.final_objective = 13.0;
  s.initial_gradient_norm = 4.0;
  s.final_gradient_norm = 0.5;
  s.support_ratio = 0.6;
  s.energy_history = {20.0, 12.5};
  s.gradient_norm_history = {1.0, 0.5};
  s.residual_history = {1e-7, 1e-7};
  s.total_seconds = 1.5;
  return s;
}

struct Fixture {
  GaitJob job = fiveLinkJob();
  GaitProblem problem = job.problem;
  StepResult step = handMadeStep(*problem.model);
  GaitSolverSummary summary = handMadeSummary();
  GaitSolution solution = defaultInitialGuess(problem, 3, 0.6);
  std::string write() const { return writeResultJson(job, step, summary, solution); }
};

TEST(ResultJson, LayoutHasTheIssuesKeysInOrderAndArraysOfTheRightLength) {
  const Fixture f;
  const std::string text = f.write();
  const json r = json::parse(text);
  const Model& model = *f.problem.model;

  // nlohmann::json sorts keys; the text keeps the written order.
  std::vector<std::size_t> at;
  for (const char* key : {"\"model\"", "\"gait\"", "\"trajectory\"", "\"impact\"", "\"metrics\"",
                          "\"validity\"", "\"convergence\"", "\"job\"", "\"solution\""}) {
    at.push_back(text.find(std::string("\n  ") + key + ": "));
    ASSERT_NE(at.back(), std::string::npos) << key;
  }
  EXPECT_TRUE(std::is_sorted(at.begin(), at.end()));
  EXPECT_EQ(r.size(), 9u);

  const json& m = r["model"];
  EXPECT_EQ(m["name"], "five_link_runner");
  EXPECT_EQ(m["urdf"], f.job.model.urdf);
  EXPECT_EQ(m["base"], "planar");
  EXPECT_EQ(m["base_link"], "torso");
  EXPECT_EQ(m["coordinates"], json({"left_hip", "left_knee", "right_hip", "right_knee",
                                    "base_pitch", "base_x", "base_z"}));
  EXPECT_EQ(m["actuated"], json({"left_hip", "left_knee", "right_hip", "right_knee"}));
  EXPECT_EQ(m["contacts"]["left"]["link"], "left_shin");
  EXPECT_EQ(m["contacts"]["right"]["point"], json({0.0, 0.0, -0.3}));
  EXPECT_EQ(m["contacts"]["left"].size(), 2u);
  // A pure name swap, listed in both directions.
  const std::vector<std::vector<std::string>> mirror = m["mirror"];
  const std::vector<std::vector<std::string>> expected = {{"left_hip", "right_hip"},
                                                          {"left_knee", "right_knee"},
                                                          {"right_hip", "left_hip"},
                                                          {"right_knee", "left_knee"}};
  EXPECT_EQ(mirror, expected);
  EXPECT_EQ(m["gravity"], json({0.0, 0.0, -9.81}));

  const json& g = r["gait"];
  EXPECT_EQ(g["stride"], 0.5);
  EXPECT_EQ(g["period"], 0.5);
  EXPECT_EQ(g["support_ratio"], 0.6);
  EXPECT_EQ(g["stance"], "left");

  const json& tr = r["trajectory"];
  const std::size_t n = f.step.samples.size();
  for (const char* key : {"t", "phase", "q", "qd", "qdd", "tau", "power", "grf"}) {
    ASSERT_TRUE(tr[key].is_array()) << key;
    EXPECT_EQ(tr[key].size(), n) << key;
  }
  EXPECT_EQ(tr.size(), 8u);
  EXPECT_EQ(tr["t"][0], 0.0);
  EXPECT_EQ(tr["t"][n - 1], 0.5);
  EXPECT_EQ(tr["t"][3], tr["t"][4]);  // take-off twice
  for (std::size_t k = 0; k < n; ++k) {
    const bool support = k < 4;
    EXPECT_EQ(tr["phase"][k], support ? "support" : "flight") << k;
    EXPECT_EQ(tr["q"][k].size(), static_cast<std::size_t>(model.nq));
    EXPECT_EQ(tr["qd"][k].size(), static_cast<std::size_t>(model.nq));
    EXPECT_EQ(tr["qdd"][k].size(), static_cast<std::size_t>(model.nq));
    EXPECT_EQ(tr["tau"][k].size(), static_cast<std::size_t>(model.n_actuated));
    EXPECT_EQ(tr["power"][k].size(), static_cast<std::size_t>(model.n_actuated));
    if (support) {
      EXPECT_EQ(tr["grf"][k], json({10.0 * static_cast<double>(k), 588.0})) << k;
    } else {
      EXPECT_TRUE(tr["grf"][k].is_null()) << k;
    }
  }
  EXPECT_EQ(tr["q"][2][6], f.step.samples[2].q(6));

  const json& im = r["impact"];
  EXPECT_EQ(im["pre_qd"].size(), static_cast<std::size_t>(model.nq));
  EXPECT_EQ(im["post_qd"].size(), static_cast<std::size_t>(model.nq));
  EXPECT_EQ(im["impulse"], json({-3.0, 40.0}));
  EXPECT_EQ(im["energy_loss_J"], 12.5);

  const json& me = r["metrics"];
  for (const char* key :
       {"energy_J", "mean_power_W", "cost_of_transport", "impact_loss_J", "abs_work_J"})
    EXPECT_TRUE(me[key].is_number()) << key;
  for (const char* list : {"joints", "left_right_mean"}) {
    ASSERT_EQ(me[list].size(), 4u) << list;
    EXPECT_EQ(me[list][1]["joint"], "left_knee");
    for (const char* key : {"peak_velocity", "peak_torque", "peak_power_positive",
                            "peak_power_negative", "mean_power"})
      EXPECT_TRUE(me[list][1][key].is_number()) << list << "." << key;
  }
  EXPECT_EQ(me["joints"][2]["peak_power_negative"], -52.0);

  EXPECT_EQ(r["validity"]["ok"], false);
  ASSERT_EQ(r["validity"]["checks"].size(), 2u);
  EXPECT_EQ(r["validity"]["checks"][1]["name"], "max_abs_joint_torque");
  EXPECT_EQ(r["validity"]["checks"][1]["detail"], "left_knee");
  EXPECT_EQ(r["validity"]["checks"][1]["limit"], 150.0);

  const json& c = r["convergence"];
  EXPECT_EQ(c["termination"], "iteration_limit");
  EXPECT_EQ(c["converged"], false);
  EXPECT_EQ(c["message"], "max_iterations reached");
  EXPECT_EQ(c["minimizer"], "lbfgs");
  EXPECT_EQ(c["iterations"], 2);
  EXPECT_EQ(c["evaluations"]["jacobian"], 6);
  EXPECT_EQ(c["residual"], 1e-7);
  EXPECT_EQ(c["gradient_norm"], 0.5);
  EXPECT_EQ(c["histories"]["energy_J"], json({20.0, 12.5}));
  EXPECT_EQ(c["histories"]["residual"].size(), 2u);
  EXPECT_EQ(c["times"]["total_seconds"], 1.5);

  EXPECT_EQ(r["job"]["cost"]["type"], "positive_work");
  EXPECT_EQ(r["job"]["constraints"]["normal_force"], true);
  EXPECT_EQ(r["job"]["samples"], 500);

  EXPECT_EQ(r["solution"]["nodes"], 3);
  EXPECT_EQ(r["solution"]["z0p"].size(), static_cast<std::size_t>(f.problem.nz0()));
  EXPECT_EQ(r["solution"]["V"].size(), 3u);
  EXPECT_EQ(r["solution"]["V"][0].size(), static_cast<std::size_t>(f.problem.nv()));
}

TEST(ResultJson, EachSampleIsOneLineAndNoNonFiniteTokenAppears) {
  const std::string text = Fixture().write();
  for (const char* bad : {"nan", "NaN", "inf", "Infinity"})
    EXPECT_EQ(text.find(bad), std::string::npos) << bad;
  std::istringstream lines(text);
  std::string line;
  int q_lines = 0;
  while (std::getline(lines, line)) {
    if (line.find("\"t\": [") != std::string::npos) {
      EXPECT_NE(line.find(']'), std::string::npos);
    }
    if (line.rfind("      [", 0) == 0) ++q_lines;
  }
  EXPECT_GE(q_lines, 7 * 6);  // q, qd, qdd, tau, power, grf (support): one line per sample
}

TEST(ResultJson, NonFiniteValuesAreErrorsNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto expectField = [](const Fixture& f, const std::string& field) {
    try {
      f.write();
      ADD_FAILURE() << "no error for " << field;
    } catch (const ApiError& e) {
      EXPECT_EQ(e.code(), "non_finite_result");
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  Fixture f;
  f.step.samples[2].qdd(3) = nan;
  expectField(f, "trajectory.qdd[2][3]");
  f = Fixture();
  f.step.samples[1].grf(1) = inf;
  expectField(f, "trajectory.grf[1][1]");
  f = Fixture();
  f.step.metrics.left_right_mean[3].mean_power = nan;
  expectField(f, "metrics.left_right_mean[3].mean_power");
  f = Fixture();
  f.summary.energy_history[1] = nan;
  expectField(f, "convergence.histories.energy_J[1]");
  f = Fixture();
  f.step.impact.energy_loss_J = -inf;
  expectField(f, "impact.energy_loss_J");
  f = Fixture();
  f.solution.V(2, 7) = nan;
  expectField(f, "solution.V[2][7]");
  f = Fixture();
  f.step.validity.checks[0].worst = nan;
  expectField(f, "validity.checks[0].worst");
}

TEST(ResultJson, WrongSizesAreErrors) {
  Fixture f;
  f.step.samples[5].tau.resize(3);
  try {
    f.write();
    ADD_FAILURE() << "no error";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.code(), "invalid_result");
    EXPECT_EQ(e.field(), "trajectory.tau[5]");
  }
  f = Fixture();
  f.step.samples[1].grf.resize(0);  // support sample without its force
  EXPECT_THROW(f.write(), ApiError);
}

// The solution warm-starts another job exactly, and the model reruns as an inline model.
TEST(ResultJson, SolutionAndModelRoundTripThroughAJob) {
  Fixture f;
  f.solution.V.setRandom();
  f.solution.V *= 80.0;
  f.solution.z0p(0) = 0.1234567890123456789;
  const json r = json::parse(f.write());

  json job = {{"model", r["model"]},
              {"gait", {{"stride", r["gait"]["stride"]}, {"period", r["gait"]["period"]}}},
              {"solver", {{"nodes", 3}}},
              {"initial_guess", r["solution"]}};
  const GaitJob again = parseJob(job.dump(), catalog());
  EXPECT_TRUE(again.model.bundled.empty());
  EXPECT_EQ(again.model.model->coordinate_names, f.problem.model->coordinate_names);
  EXPECT_EQ(again.model.mirror, f.job.model.mirror);
  ASSERT_TRUE(again.solver.warm_start);
  EXPECT_EQ(again.start.z0p, f.solution.z0p);  // bit for bit
  EXPECT_EQ(again.start.V, f.solution.V);
  EXPECT_EQ(again.problem.mirror, f.problem.mirror);
}

// The CSV table of the trajectory: the header names every column, one row per sample, the
// doubles read back exactly, flight rows leave the ground force empty.
TEST(ResultCsv, OneRowPerSampleWithExactNumbers) {
  Fixture f;
  const std::string csv = resultCsv(f.write());
  std::istringstream in(csv);
  std::string header;
  std::getline(in, header);
  const int nq = f.problem.model->nq, na = f.problem.model->n_actuated;
  const auto columns = std::count(header.begin(), header.end(), ',') + 1;
  EXPECT_EQ(columns, 2 + 3 * nq + 2 * na + 2);
  EXPECT_EQ(header.rfind("t,phase,q.", 0), 0u) << header;
  EXPECT_NE(header.find(",tau." + f.problem.model->coordinate_names[0] + ","), std::string::npos);
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(line);
  ASSERT_EQ(rows.size(), f.step.samples.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    std::vector<std::string> cells;
    std::stringstream row(rows[i]);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (rows[i].back() == ',') cells.push_back("");
    ASSERT_EQ(static_cast<long>(cells.size()), columns) << rows[i];
    const StepSample& s = f.step.samples[i];
    EXPECT_EQ(std::stod(cells[0]), s.t);
    EXPECT_EQ(cells[1], s.phase == StepPhase::kSupport ? "support" : "flight");
    for (int k = 0; k < nq; ++k) EXPECT_EQ(std::stod(cells[2 + k]), s.q(k));
    for (int k = 0; k < na; ++k) EXPECT_EQ(std::stod(cells[2 + 3 * nq + k]), s.tau(k));
    if (s.phase == StepPhase::kSupport) {
      EXPECT_EQ(std::stod(cells[columns - 1]), s.grf(1));
    } else {
      EXPECT_EQ(cells[columns - 1], "");
    }
  }
  EXPECT_THROW(resultCsv("{}"), ApiError);
}

}  // namespace
}  // namespace gaitopt::api
