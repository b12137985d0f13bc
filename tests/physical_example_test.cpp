// The physical examples solved as the CLI solves them (job parsed by api/, default guess,
// solveGait, sampleStep): positive work (no regeneration) with every physical-validity
// condition, joint position limits included, held by the penalty. Each must stop by its
// convergence test at a periodic step whose validity report shows no violation. Minutes each:
// ctest runs the five-link runner's, `make test-long` the 3D biped's.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "api/gait_job.hpp"
#include "api/model_catalog.hpp"
#include "core/result/step_sampler.hpp"
#include "core/solver/gait_solver.hpp"

namespace gaitopt {
namespace {

class PhysicalExample : public ::testing::TestWithParam<const char*> {};

TEST_P(PhysicalExample, ConvergesToAPeriodicStepWithoutViolations) {
  const std::string name = GetParam();
  std::ifstream file(std::string(GAITOPT_EXAMPLES_DIR) + "/" + name);
  ASSERT_TRUE(file) << "examples/" << name << " not found";
  std::stringstream text;
  text << file.rdbuf();
  const api::ModelCatalog catalog = api::ModelCatalog::load(GAITOPT_MODELS_DIR);
  const api::GaitJob job = api::parseJob(text.str(), catalog);
  ASSERT_TRUE(job.solver.physical.any());
  ASSERT_TRUE(job.solver.physical.joint_limits);
  const GaitProblem& problem = job.problem;
  GaitSolution solution = job.start;
  const GaitSolverSummary summary = solveGait(problem, job.solver, solution);
  std::printf("%s", summary.fullReport().c_str());
  ASSERT_EQ(summary.termination, SolverTermination::kConverged) << summary.fullReport();
  EXPECT_LT(summary.final_residual, job.solver.continuity_tolerance);

  const StepResult r = sampleStep(problem, solution, job.sampler);
  for (const ValidityCheck& c : r.validity.checks) {
    std::printf("%-4s %-26s %12.5g (limit %g) at t = %.4f s %s\n", c.ok ? "ok" : "FAIL",
                c.name.c_str(), c.worst, c.limit, c.t, c.detail.c_str());
    EXPECT_TRUE(c.ok) << c.name << " " << c.detail << ": " << c.worst << " against " << c.limit;
  }
  std::printf("E %.4f J, mean power %.3f W, impact loss %.4f J\n", r.metrics.energy_J,
              r.metrics.mean_power_W, r.metrics.impact_loss_J);
}

INSTANTIATE_TEST_SUITE_P(Examples, PhysicalExample,
                         ::testing::Values("five_link_running_physical.json",
                                           "biped12_running_physical.json"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           return std::string(info.index == 0 ? "FiveLink" : "Biped12");
                         });

}  // namespace
}  // namespace gaitopt
