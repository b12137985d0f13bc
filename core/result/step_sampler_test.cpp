#include "core/result/step_sampler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/crba.hpp"
#include "core/dynamics/energy.hpp"
#include "core/dynamics/impact_map.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/rnea.hpp"
#include "core/dynamics/workspace.hpp"
#include "core/solver/adjoint_gradient.hpp"
#include "core/solver/continuity_restoration.hpp"
#include "core/solver/gait_objective.hpp"
#include "core/solver/initial_guess.hpp"
#include "tests/support/step_checks.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

using namespace gaitopt::testing;

// The hand guess of ContinuityRestoration.ReachesAPeriodicStepWhoseWorkEqualsTheImpactLoss
// (core/solver/gait_solver_test.cpp): stance hip forward, knees slightly bent, the default
// guess's ballistic pre-landing velocity, alpha 0.7, M = 10.
GaitSolution handGuess(const GaitProblem& p) {
  GaitSolution guess = defaultInitialGuess(p, 10, 0.7);
  guess.z0p.head(4) << -0.3, 0.15, 0.3, 0.15;  // left hip, left knee, right hip, right knee
  return guess;
}

// A periodic step (take-off continuity restored to |c| < 1e-6 by the recipe of that test,
// about 20 s) and its sampled result with the default options.
struct PeriodicStep {
  GaitProblem problem;
  GaitSolution solution;
  RestorationSummary restoration;
  StepResult result;
};

const PeriodicStep& periodicStep() {
  static const PeriodicStep step = [] {
    PeriodicStep s;
    s.problem = testing::fiveLinkRunningProblem();
    AdjointOptions options;
    options.rtol = options.atol = options.rtol_adjoint = options.atol_adjoint = 1e-10;
    AdjointGradient adjoint(s.problem, 10, options);
    GaitObjective objective(adjoint, 16.0);  // the solver's default, 4 / T^2 [rad/s^2]
    const GaitSolution guess = handGuess(s.problem);
    Eigen::VectorXd y = objective.pack(guess.z0p, guess.V);
    RestorationOptions ro;
    ro.max_iterations = 60;
    s.restoration = restoreContinuity(objective, y, ro);
    objective.unpack(y, s.solution.z0p, s.solution.V);
    s.result = sampleStep(s.problem, s.solution);
    return s;
  }();
  return step;
}

// One test for everything that needs the periodic step: ctest runs each test in its own
// process, so the ~20 s restoration is paid once instead of once per property.
TEST(StepSampler, PeriodicStepObeysDynamicsBoundaryConditionsAndEnergyBalance) {
  const PeriodicStep& s = periodicStep();
  ASSERT_LT(s.restoration.final_residual, 1e-6) << s.restoration.message;
  const StepResult& r = s.result;
  {
    SCOPED_TRACE("sample grid");
    checkSampleGrid(s.problem, r, StepSamplerOptions{}.samples);
  }
  {
    SCOPED_TRACE("dynamics at the samples");
    checkDynamicsAtSamples(s.problem, s.solution, r);
  }
  {
    SCOPED_TRACE("time derivatives");
    StepSamplerOptions fine;
    fine.samples = 20000;
    checkTimeDerivatives(sampleStep(s.problem, s.solution, fine),
                         static_cast<int>(s.solution.V.rows()));
  }
  {
    SCOPED_TRACE("boundary conditions");
    checkBoundaryConditions(s.problem, s.solution, r);
  }
  {
    SCOPED_TRACE("energy and metrics");
    checkEnergyAndMetrics(s.problem, r);
  }
  {
    SCOPED_TRACE("validity");
    checkValidityReport(s.problem, r, StepSamplerOptions{}.friction_coefficient);
  }
  std::printf("periodic step: E %.6f J, impact loss %.6f J, |work| %.3f J, alpha %.4f, valid %d\n",
              r.metrics.energy_J, r.metrics.impact_loss_J, r.metrics.abs_work_J, r.support_ratio,
              static_cast<int>(r.validity.ok()));
}

// The split by alpha with its floor of 100 per phase, on the (not periodic) hand guess.
TEST(StepSampler, SplitsTheSamplesByTheSupportRatio) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  const GaitSolution guess = handGuess(p);
  StepSamplerOptions options;
  options.samples = 200;  // 0.7 * 200 = 140 support samples would leave 60 in flight
  const StepResult small = sampleStep(p, guess, options);
  ASSERT_EQ(small.samples.size(), 200u);
  EXPECT_EQ(lastSupport(small), 99);
  options.samples = 1001;
  const StepResult large = sampleStep(p, guess, options);
  {
    SCOPED_TRACE("1001 samples");
    checkSampleGrid(p, large, 1001);
  }
  EXPECT_EQ(lastSupport(large), 700);  // round(0.7 * 1001) = 701 support samples
  // Uniform in t within each phase.
  EXPECT_DOUBLE_EQ(large.samples[1].t, 0.7 * p.period / 700);
  EXPECT_DOUBLE_EQ(large.samples[702].t, p.period * (0.7 + 0.3 / 299));
  // The same trajectory whatever the sampling: the take-off states agree. Not to the last
  // digit: CVODES sizes its first step by the first output time, so the step sequences differ,
  // and the open-loop step amplifies the local error (1e-12) about 1e4 times.
  EXPECT_LT((small.samples[99].q - large.samples[700].q).norm(), 1e-8);
  EXPECT_LT((small.samples[100].qd - large.samples[701].qd).norm(), 1e-8);
  EXPECT_NEAR(small.metrics.energy_J, large.metrics.energy_J, 1e-9 * large.metrics.abs_work_J);
}

TEST(StepSampler, BadInputThrowsProblemErrorNamingTheField) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  const GaitSolution good = handGuess(p);
  auto fieldOf = [&](const GaitSolution& solution, const StepSamplerOptions& options) {
    try {
      sampleStep(p, solution, options);
    } catch (const ProblemError& e) {
      return e.field();
    }
    return ProblemField::kBase;  // no error
  };
  using F = ProblemField;
  GaitSolution bad = good;
  bad.z0p.conservativeResize(p.nz0() - 1);
  EXPECT_EQ(fieldOf(bad, {}), F::kSolution);
  bad = good;
  bad.V.conservativeResize(Eigen::NoChange, p.nv() - 1);
  EXPECT_EQ(fieldOf(bad, {}), F::kSolution);
  bad = good;
  bad.V(3, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(fieldOf(bad, {}), F::kSolution);
  bad = good;
  bad.z0p(p.nz0() - 1) = 1.0;  // alpha
  EXPECT_EQ(fieldOf(bad, {}), F::kSolution);
  StepSamplerOptions options;
  options.samples = StepSamplerOptions::kMinSamples - 1;
  EXPECT_EQ(fieldOf(good, options), F::kSamples);
  options.samples = StepSamplerOptions::kMaxSamples + 1;
  EXPECT_EQ(fieldOf(good, options), F::kSamples);
  options = {};
  options.integration_tolerance = 0.0;
  EXPECT_EQ(fieldOf(good, options), F::kIntegrationTolerance);
}

}  // namespace
}  // namespace gaitopt
