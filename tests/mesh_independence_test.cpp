// Mesh independence: refining the control mesh M = 25 -> 50 -> 100 nodes per phase converges
// to one optimum. Shown as optimal-control mesh refinement is: the faithful problem (five-link
// runner, S = 0.5 m, T = 0.5 s, net work with the default torque-squared regularisation) is
// solved at M = 25 from the default guess with a tighter gradient test (1e-3: the default one
// is relative to the guess's gradient and stops while the objective still falls), then at
// M = 50 from that and at M = 100 from the M = 50 result, each resampled and each to its own
// convergence test. Why warm starts and a held support ratio:
//   - the net-work optimum is degenerate (docs/results.md, "What an independent solve found",
//     2): independent solves end in different members of a family of ~0 J steps, which says
//     nothing about M;
//   - with alpha free, the regularised objective keeps falling towards alpha -> 1 (no flight),
//     a limit no solve reaches, and solves stop wherever the valley flattens below their test
//     (docs/results.md); holding alpha at 0.7 (GaitSolverOptions::fixed_support_ratio) gives
//     the non-degenerate variant an energy tolerance needs (docs/results.md, "What an
//     independent solve found", 6).
// Tolerances, with their scales (note 6): the minimised objective (E + rho int |tau|^2 dtau,
// about 0.8 J here, far from 0): M = 50 and M = 100 within 1 % relative, and each refinement
// changing it less than the one before (the discretisation error falls); the energy E within
// 1 % of the step's scale, the integral of |joint power| (about 230 J), since E itself is
// within hundredths of a joule of its bound 0.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "core/result/step_sampler.hpp"
#include "core/solver/gait_solver.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

struct MeshSolve {
  int nodes = 0;
  GaitSolverSummary summary;
  StepResult step;
};

MeshSolve solveAt(const GaitProblem& p, int nodes, double gradient_tolerance,
                  GaitSolution& solution) {
  GaitSolverOptions options;
  options.nodes = nodes;
  options.fixed_support_ratio = 0.7;
  options.gradient_tolerance = gradient_tolerance;
  MeshSolve s;
  s.nodes = nodes;
  s.summary = solveGait(p, options, solution);  // resamples a warm start to `nodes`
  std::printf("%s", s.summary.fullReport().c_str());
  s.step = sampleStep(p, solution);
  std::printf("M = %d: objective %.6f, E %.6f J, |work| %.3f J, alpha %.4f\n", nodes,
              s.summary.final_objective, s.step.metrics.energy_J, s.step.metrics.abs_work_J,
              s.step.support_ratio);
  return s;
}

TEST(MeshIndependence, RefinedMeshesReachTheSameOptimum) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  GaitSolution solution = defaultInitialGuess(p, 25, 0.7);
  std::vector<MeshSolve> solves;
  for (const auto& [nodes, tolerance] :
       {std::pair{25, 1e-3}, std::pair{50, 1e-2}, std::pair{100, 1e-2}}) {
    solves.push_back(solveAt(p, nodes, tolerance, solution));
    const MeshSolve& s = solves.back();
    ASSERT_EQ(s.summary.termination, SolverTermination::kConverged)
        << "M = " << nodes << ": " << s.summary.message;
    EXPECT_LT(s.summary.final_residual, 1e-6) << "M = " << nodes;
    EXPECT_EQ(s.step.support_ratio, 0.7) << "M = " << nodes;  // held exactly
  }
  const double j25 = solves[0].summary.final_objective, j50 = solves[1].summary.final_objective,
               j100 = solves[2].summary.final_objective;
  std::printf("objective changes: 25 -> 50: %.3e, 50 -> 100: %.3e\n", j50 - j25, j100 - j50);
  EXPECT_NEAR(j50, j100, 1e-2 * std::max(j50, j100));
  EXPECT_LT(std::abs(j100 - j50), std::abs(j50 - j25));
  for (const MeshSolve& a : solves) {
    for (const MeshSolve& b : solves) {
      if (a.nodes >= b.nodes) continue;
      SCOPED_TRACE("M = " + std::to_string(a.nodes) + " against M = " + std::to_string(b.nodes));
      const double work_scale = std::max(a.step.metrics.abs_work_J, b.step.metrics.abs_work_J);
      EXPECT_NEAR(a.step.metrics.energy_J, b.step.metrics.energy_J, 1e-2 * work_scale);
    }
  }
}

}  // namespace
}  // namespace gaitopt
