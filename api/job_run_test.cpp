#include "api/job_run.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace gaitopt::api {
namespace {

using nlohmann::json;

// A short solve of the faithful five-link job (three minimiser iterations).
JobOutcome solveWithThreads(int threads) {
  static const ModelCatalog catalog = ModelCatalog::load(GAITOPT_MODELS_DIR);
  const json job = {{"model", {{"bundled", "five_link_runner"}}},
                    {"gait", {{"stride", 0.5}, {"period", 0.5}}},
                    {"solver", {{"max_iterations", 3}, {"threads", threads}}}};
  JobRunOptions run;
  run.figures = false;
  return runJob(parseJob(job.dump(), catalog), run);
}

// `solver.threads: 2` integrates the flight phase on a second thread: the same solve, bit for
// bit, and the same result document but for the setting itself and the times.
TEST(JobRun, TwoThreadsGiveTheSameResult) {
  const JobOutcome one = solveWithThreads(1);
  const JobOutcome two = solveWithThreads(2);
  EXPECT_EQ(one.summary.iterations, 3);
  EXPECT_EQ(one.summary.iterations, two.summary.iterations);
  EXPECT_EQ(one.summary.function_evaluations, two.summary.function_evaluations);
  EXPECT_EQ(one.summary.final_energy, two.summary.final_energy);
  EXPECT_EQ(one.summary.final_residual, two.summary.final_residual);
  EXPECT_EQ(one.solution.z0p, two.solution.z0p);
  EXPECT_EQ(one.solution.V, two.solution.V);
  json a = json::parse(one.result_json), b = json::parse(two.result_json);
  EXPECT_EQ(a["job"]["solver"]["threads"], 1);
  EXPECT_EQ(b["job"]["solver"]["threads"], 2);
  for (json* doc : {&a, &b}) {
    (*doc)["job"]["solver"].erase("threads");
    (*doc)["convergence"].erase("times");
  }
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace gaitopt::api
