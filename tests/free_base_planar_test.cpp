// The planar base is the free base's special case: the five-link runner (its legs in one plane,
// symmetric about it) given as an inline URDF on the free base and solved from the default guess
// stays in the sagittal plane (base_y, base_yaw, base_roll and their rates zero throughout, to
// 1e-9), and the planar solution, lifted onto the free base, is a periodic step of the free
// problem with the same objective (1e-6 relative), motion (1e-6) and energy (1e-6 of the step's
// integral of |power|: E is near 0, and the two integrations, of 25 and 35 states, differ by
// their error control's 1e-12 times the step's amplification).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "api/gait_job.hpp"
#include "api/job_run.hpp"
#include "core/result/step_sampler.hpp"
#include "core/solver/adjoint_gradient.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

// The held support ratio makes the regularised net-work problem well posed (docs/results.md).
constexpr const char* kPlanarJob = R"({"model": {"bundled": "five_link_runner"},
  "gait": {"stride": 0.5, "period": 0.5, "support_ratio": 0.7}})";

// The same robot as a user would bring it: its URDF inline, on the free base.
std::string freeJob() {
  nlohmann::json job = nlohmann::json::parse(R"({
    "model": {"base": "free",
              "contacts": {"left": {"link": "left_shin", "point": [0, 0, -0.3]},
                           "right": {"link": "right_shin", "point": [0, 0, -0.3]}},
              "mirror": [["left_hip", "right_hip"], ["left_knee", "right_knee"]]},
    "gait": {"stride": 0.5, "period": 0.5, "support_ratio": 0.7}})");
  job["model"]["urdf"] = testing::readModelFile("five_link_runner.urdf");
  return job.dump();
}

// z0' of the planar problem on the free base: the lateral coordinates and rates zero.
Eigen::VectorXd lift(const GaitProblem& planar, const GaitProblem& free,
                     const Eigen::VectorXd& z0p) {
  const Model& pm = *planar.model;
  const Model& fm = *free.model;
  Eigen::VectorXd out = Eigen::VectorXd::Zero(free.nz0());
  for (int i = 0; i < pm.nq; ++i) {
    const int j = fm.requireCoordinateIndex(pm.coordinate_names[i]);
    if (i < planar.ns) out(j) = z0p(i);     // the support posture (theta, pitch)
    out(free.ns + j) = z0p(planar.ns + i);  // the pre-landing velocities
  }
  out(free.nz0() - 1) = z0p(planar.nz0() - 1);
  return out;
}

TEST(FreeBase, ThePlanarRunnerOnTheFreeBaseRunsInItsPlane) {
  const api::ModelCatalog catalog = api::ModelCatalog::load(GAITOPT_MODELS_DIR);
  const api::GaitJob planar = api::parseJob(kPlanarJob, catalog);
  const api::GaitJob free = api::parseJob(freeJob(), catalog);
  ASSERT_EQ(free.model.model->base, FloatingBase::kFree);
  EXPECT_EQ(free.problem.lateral_offset, 0.0);
  api::JobRunOptions run;
  run.figures = false;
  const api::JobOutcome p = api::runJob(planar, run);
  const api::JobOutcome f = api::runJob(free, run);
  std::printf("planar: %s\nfree:   %s\n", p.summary.briefReport().c_str(),
              f.summary.briefReport().c_str());
  ASSERT_TRUE(p.summary.converged()) << p.summary.fullReport();
  ASSERT_TRUE(f.summary.converged()) << f.summary.fullReport();
  EXPECT_LT(f.summary.final_residual, 1e-6);
  ASSERT_TRUE(f.step.has_value());

  // The free solve from the default guess never leaves the sagittal plane.
  const Model& fm = *free.model.model;
  double lateral = 0.0;
  for (const StepSample& s : f.step->samples) {
    for (const char* name : {"base_y", "base_yaw", "base_roll"}) {
      const int i = fm.requireCoordinateIndex(name);
      lateral = std::max({lateral, std::abs(s.q(i)), std::abs(s.qd(i)), std::abs(s.qdd(i))});
    }
  }
  std::printf("largest lateral coordinate, rate or acceleration: %.3e\n", lateral);
  EXPECT_LE(lateral, 1e-9);

  // The planar solution on the free base: the same step.
  GaitSolution lifted;
  lifted.z0p = lift(planar.problem, free.problem, p.solution.z0p);
  lifted.V = p.solution.V;  // joint accelerations, the same joints in the same order
  AdjointOptions options;
  options.torque_weight = planar.solver.torque_weight;
  options.penalty_weight = 0.0;
  // Both evaluated far tighter than the solves' 1e-10: what is compared is the two bases'
  // dynamics, not two integrations' truncation errors on their different step sequences.
  options.rtol = options.atol = 1e-13;
  ObjectiveValue on_planar, on_free;
  AdjointGradient planar_adjoint(planar.problem, planar.solver.nodes, options);
  AdjointGradient free_adjoint(free.problem, free.solver.nodes, options);
  ASSERT_TRUE(planar_adjoint.evaluate(p.solution.z0p, p.solution.V, on_planar).ok);
  ASSERT_TRUE(free_adjoint.evaluate(lifted.z0p, lifted.V, on_free).ok);
  std::printf("objective planar %.12g free %.12g; E planar %.12g free %.12g J; |c| %.2e %.2e\n",
              on_planar.objective, on_free.objective, on_planar.net_work, on_free.net_work,
              on_planar.residual_norm, on_free.residual_norm);
  EXPECT_LT(on_free.residual_norm, 1e-6);
  EXPECT_NEAR(on_free.objective, on_planar.objective, 1e-6 * std::abs(on_planar.objective));
  const StepResult rp = sampleStep(planar.problem, p.solution, planar.sampler);
  EXPECT_NEAR(on_free.net_work, on_planar.net_work, 1e-6 * rp.metrics.abs_work_J);
  const StepResult rf = sampleStep(free.problem, lifted, free.sampler);
  ASSERT_EQ(rp.samples.size(), rf.samples.size());
  double worst = 0.0;
  const Model& pm = *planar.model.model;
  for (std::size_t k = 0; k < rp.samples.size(); ++k) {
    for (int i = 0; i < pm.nq; ++i) {
      const int j = fm.requireCoordinateIndex(pm.coordinate_names[i]);
      worst = std::max(worst, std::abs(rp.samples[k].q(i) - rf.samples[k].q(j)));
    }
    worst = std::max(worst, (rp.samples[k].tau - rf.samples[k].tau).cwiseAbs().maxCoeff() / 100.0);
  }
  std::printf("largest difference of the two samplings: %.3e (rad, m, 100 N m)\n", worst);
  EXPECT_LT(worst, 1e-6);
  EXPECT_NEAR(rf.metrics.energy_J, rp.metrics.energy_J, 1e-6 * rp.metrics.abs_work_J);
}

}  // namespace
}  // namespace gaitopt
