// The faithful example: the reference's five-link runner (Table 1 robot,
// S = 0.5 m, T = 0.5 s, net work, eq. 9) solved from the default initial guess with each
// minimiser and default options. It must stop by its own convergence test at a periodic step
// (||c|| < 1e-6) whose mean power is at or below the reference's 45.1 W, and the sampled step
// must satisfy every law the dynamics core can check (tests/support/step_checks.hpp).
#include <gtest/gtest.h>

#include <cstdio>

#include "core/result/step_sampler.hpp"
#include "core/solver/gait_solver.hpp"
#include "tests/support/step_checks.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

class FiveLinkRunning : public ::testing::TestWithParam<MinimizerType> {};

TEST_P(FiveLinkRunning, ConvergesFromTheDefaultGuessToAValidPeriodicStep) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  GaitSolverOptions options;
  options.minimizer = GetParam();
  GaitSolution solution = defaultInitialGuess(p, options.nodes);
  const GaitSolverSummary summary = solveGait(p, options, solution);
  std::printf("%s", summary.fullReport().c_str());
  ASSERT_EQ(summary.termination, SolverTermination::kConverged) << summary.fullReport();
  EXPECT_LT(summary.final_residual, options.continuity_tolerance);

  const StepResult r = sampleStep(p, solution);
  std::printf("E %.6f J, mean power %.4f W, impact loss %.6f J, |work| %.3f J, alpha %.4f\n",
              r.metrics.energy_J, r.metrics.mean_power_W, r.metrics.impact_loss_J,
              r.metrics.abs_work_J, r.support_ratio);
  EXPECT_LE(r.metrics.mean_power_W, 45.1);
  // The solver's energy is the adjoint's quadrature at its tolerances, the result's an
  // independent integration at 1e-12: they agree to 1e-6 of the step's |work|.
  EXPECT_NEAR(r.metrics.energy_J, summary.final_energy, 1e-6 * r.metrics.abs_work_J);
  {
    SCOPED_TRACE("sample grid");
    testing::checkSampleGrid(p, r, StepSamplerOptions{}.samples);
  }
  {
    SCOPED_TRACE("dynamics at the samples");
    testing::checkDynamicsAtSamples(p, solution, r);
  }
  {
    SCOPED_TRACE("boundary conditions");
    testing::checkBoundaryConditions(p, solution, r);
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
    testing::checkValidityReport(p, r, StepSamplerOptions{}.friction_coefficient);
  }
}

INSTANTIATE_TEST_SUITE_P(Minimizers, FiveLinkRunning,
                         ::testing::Values(MinimizerType::kLbfgs,
                                           MinimizerType::kConjugateGradient),
                         [](const ::testing::TestParamInfo<MinimizerType>& info) {
                           return std::string(info.param == MinimizerType::kLbfgs ? "Lbfgs" : "CG");
                         });

}  // namespace
}  // namespace gaitopt
