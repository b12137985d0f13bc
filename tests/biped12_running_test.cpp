// The 3D biped's example (examples/biped12_running.json: biped12 on its free base, S = 0.5 m,
// T = 0.5 s, net work) solved from the default initial guess as a user's job: it must stop by
// its own convergence test at a periodic step (||c|| < 1e-6), and the sampled step must obey
// every law the dynamics core can check: the equations of motion with the ground force, the
// stance foot held, take-off continuity, the impact map, periodicity through the left/right
// reflection (joints swapped, base_y, base_yaw and base_roll mirrored about the landing
// point), the energy equal to the impact loss and the work-energy balance of each phase.
#include <gtest/gtest.h>

#include <cstdio>

#include "api/gait_job.hpp"
#include "api/job_run.hpp"
#include "tests/support/step_checks.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

TEST(Biped12Running, TheExampleConvergesToAPeriodicStepThatObeysTheLaws) {
  const api::ModelCatalog catalog = api::ModelCatalog::load(GAITOPT_MODELS_DIR);
  const api::GaitJob job =
      api::parseJob(api::readTextFile(GAITOPT_EXAMPLES_DIR "/biped12_running.json"), catalog);
  ASSERT_EQ(job.model.model->base, FloatingBase::kFree);
  api::JobRunOptions run;
  run.figures = false;
  const api::JobOutcome out = api::runJob(job, run);
  const GaitSolverSummary& summary = out.summary;
  std::printf("%s", summary.fullReport().c_str());
  ASSERT_EQ(summary.termination, SolverTermination::kConverged) << summary.fullReport();
  EXPECT_LT(summary.final_residual, 1e-6);
  ASSERT_TRUE(out.step.has_value()) << out.sample_error;
  const GaitProblem& p = job.problem;
  const StepResult& r = *out.step;
  std::printf("E %.6f J, mean power %.4f W, impact loss %.6f J, |work| %.3f J, alpha %.4f\n",
              r.metrics.energy_J, r.metrics.mean_power_W, r.metrics.impact_loss_J,
              r.metrics.abs_work_J, r.support_ratio);
  EXPECT_NEAR(r.metrics.energy_J, summary.final_energy, 1e-6 * r.metrics.abs_work_J);
  {
    SCOPED_TRACE("sample grid");
    testing::checkSampleGrid(p, r, job.sampler.samples);
  }
  {
    SCOPED_TRACE("dynamics at the samples");
    testing::checkDynamicsAtSamples(p, out.solution, r);
  }
  {
    SCOPED_TRACE("boundary conditions and the reflection's periodicity");
    testing::checkBoundaryConditions(p, out.solution, r);
  }
  {
    SCOPED_TRACE("energy and metrics");
    testing::checkEnergyAndMetrics(p, r);
  }
  {
    SCOPED_TRACE("work-energy balance per phase");
    testing::checkWorkEnergyPerPhase(p, r);
  }
  {
    SCOPED_TRACE("validity report");
    testing::checkValidityReport(p, r, job.sampler.friction_coefficient);
  }
}

}  // namespace
}  // namespace gaitopt
