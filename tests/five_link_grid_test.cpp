// The five-link runner from the default initial guess across the strides and periods a user
// would try: strides 0.3-1.0 m, periods 0.35-0.6 s. Every pair must converge by the solver's own
// test to a periodic step (|c| < 1e-6) whose energy balances the impact loss. `make test` runs
// three of them (Subset), `make test-long` every pair (about 3 minutes here).
#include <gtest/gtest.h>

#include <cstdio>

#include "core/result/step_sampler.hpp"
#include "core/solver/gait_solver.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

struct Gait {
  double stride;  // [m]
  double period;  // [s]
};

class FiveLinkGrid : public ::testing::TestWithParam<Gait> {};

TEST_P(FiveLinkGrid, ConvergesFromTheDefaultGuess) {
  GaitSpec spec = testing::fiveLinkRunningSpec();
  spec.stride = GetParam().stride;
  spec.period = GetParam().period;
  const GaitProblem p = makeGaitProblem(testing::fiveLinkRunner(), spec);
  GaitSolverOptions options;
  GaitSolution solution = defaultInitialGuess(p, options.nodes);
  const GaitSolverSummary summary = solveGait(p, options, solution);
  std::printf("S = %.2f m, T = %.2f s: %s\n", spec.stride, spec.period,
              summary.briefReport().c_str());
  ASSERT_EQ(summary.termination, SolverTermination::kConverged) << summary.fullReport();
  EXPECT_LT(summary.final_residual, 1e-6);
  const StepResult r = sampleStep(p, solution);
  // With regeneration the net work is the kinetic energy the landing loses (1e-3 of the step's
  // integral of |power|, the scale of an energy near zero).
  EXPECT_NEAR(r.metrics.energy_J, r.impact.energy_loss_J, 1e-3 * r.metrics.abs_work_J);
}

std::string gaitName(const ::testing::TestParamInfo<Gait>& info) {
  char name[64];
  std::snprintf(name, sizeof(name), "S%03dcm_T%03dms",
                static_cast<int>(100 * info.param.stride + 0.5),
                static_cast<int>(1000 * info.param.period + 0.5));
  return name;
}

// Two corners of the grid, and S = 0.7 m, T = 0.5 s, a step whose guess once could not be made
// periodic.
INSTANTIATE_TEST_SUITE_P(Subset, FiveLinkGrid,
                         ::testing::Values(Gait{0.3, 0.35}, Gait{1.0, 0.6}, Gait{0.7, 0.5}),
                         gaitName);
// The rest of the grid: strides 0.3, 0.5, 0.7, 1.0 m x periods 0.35, 0.45, 0.6 s.
INSTANTIATE_TEST_SUITE_P(Rest, FiveLinkGrid,
                         ::testing::Values(Gait{0.3, 0.45}, Gait{0.3, 0.6}, Gait{0.5, 0.35},
                                           Gait{0.5, 0.45}, Gait{0.5, 0.6}, Gait{0.7, 0.35},
                                           Gait{0.7, 0.45}, Gait{0.7, 0.6}, Gait{1.0, 0.35},
                                           Gait{1.0, 0.45}),
                         gaitName);

}  // namespace
}  // namespace gaitopt
