// Whole solves from the default initial guess with default GaitSolverOptions: the faithful
// example (the reference's five-link runner, S = 0.5 m, T = 0.5 s, net work,
// tests/support/test_models.hpp) once per minimiser (L-BFGS, conjugate gradient), and the same
// step on the 3D biped12 on its free base (examples/biped12_running.json) with L-BFGS; and
// both L-BFGS solves again with the flight phase on a second thread (`solver.threads: 2`,
// api/phase_thread.hpp), "/lbfgs_2threads". Then the physical example jobs as a user runs them
// (examples/*_physical.json, parsed by api::parseJob), on one thread and on two.
//
// A solve takes seconds to minutes, so each benchmark runs exactly one iteration and one
// repetition (Iterations(1) ignores --benchmark_min_time, Repetitions(1) --benchmark_repetitions,
// both of which scripts/run-benchmarks.sh may pass); its time is wall-clock seconds. The
// counters are plain values of the solver's summary, not rates:
//   converged (1/0), iterations, restoration_iterations, trial_points (function evaluations
//   of the line searches), gradients, takeoff_jacobians, final_c (||c||), E_J (net actuator
//   work, eq. 9), mean_power_W (E / T), total_s, and per minimiser iteration the forward,
//   adjoint, take-off Jacobian and line-search seconds (*_s_per_iter), plus restoration_s
//   (phase 1, once per solve); for the example jobs also valid (1/0: every physical check of
//   the sampled step passes).
// The solver's full report is printed to stdout after each solve.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>

#include "api/gait_job.hpp"
#include "api/model_catalog.hpp"
#include "api/phase_thread.hpp"
#include "core/result/step_sampler.hpp"
#include "core/solver/gait_solver.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

// Solves from `start` (timed) and sets the benchmark's counters from the summary; `sampler`
// given, also samples the step (untimed) and counts whether it is physically valid.
void timeSolve(benchmark::State& state, const GaitProblem& problem, GaitSolverOptions options,
               const GaitSolution& start, int threads,
               const StepSamplerOptions* sampler = nullptr) {
  std::optional<api::PhaseThread> phase_thread;
  if (threads == 2) options.phase_executor = &phase_thread.emplace();
  GaitSolverSummary summary;
  GaitSolution solution;
  for (auto _ : state) {
    state.PauseTiming();
    solution = start;
    state.ResumeTiming();
    try {
      summary = solveGait(problem, options, solution);
    } catch (const std::exception& e) {
      state.SkipWithError((std::string("solveGait threw: ") + e.what()).c_str());
      return;
    }
    benchmark::DoNotOptimize(solution.z0p.data());
  }

  std::printf("%s", summary.fullReport().c_str());
  const double per_iteration = 1.0 / std::max(summary.iterations, 1);
  const double mean_power = summary.final_energy / problem.period;
  std::printf("E %.6f J, T %.3f s, mean power E / T %.4f W, |c| %.3e, total %.3f s\n",
              summary.final_energy, problem.period, mean_power, summary.final_residual,
              summary.total_seconds);
  std::fflush(stdout);

  auto& c = state.counters;
  using benchmark::Counter;
  c["converged"] = Counter(summary.converged() ? 1.0 : 0.0);
  c["iterations"] = Counter(summary.iterations);
  c["restoration_iterations"] = Counter(summary.restoration_iterations);
  c["trial_points"] = Counter(summary.function_evaluations);
  c["gradients"] = Counter(summary.gradient_evaluations);
  c["takeoff_jacobians"] = Counter(summary.jacobian_evaluations);
  c["final_c"] = Counter(summary.final_residual);
  c["E_J"] = Counter(summary.final_energy);
  c["mean_power_W"] = Counter(mean_power);
  c["total_s"] = Counter(summary.total_seconds);
  c["forward_s_per_iter"] = Counter(summary.forward_seconds * per_iteration);
  c["adjoint_s_per_iter"] = Counter(summary.adjoint_seconds * per_iteration);
  c["jacobian_s_per_iter"] = Counter(summary.jacobian_seconds * per_iteration);
  c["line_search_s_per_iter"] = Counter(summary.line_search_seconds * per_iteration);
  c["restoration_s"] = Counter(summary.restoration_seconds);
  if (sampler != nullptr) {
    const StepResult step = sampleStep(problem, solution, *sampler);
    for (const ValidityCheck& check : step.validity.checks)
      if (!check.ok)
        std::printf("validity check failed: %s %s, worst %.6g against %.6g\n", check.name.c_str(),
                    check.detail.c_str(), check.worst, check.limit);
    c["valid"] = Counter(step.validity.ok() ? 1.0 : 0.0);
  }
}

void solveRunning(benchmark::State& state, GaitProblem (*makeProblem)(), MinimizerType minimizer,
                  int threads) {
  const GaitProblem problem = makeProblem();
  GaitSolverOptions options;
  options.minimizer = minimizer;
  timeSolve(state, problem, options, defaultInitialGuess(problem, options.nodes), threads);
}

// An example job of examples/, parsed as gaitoptd and `gaitopt solve` parse it.
void solveExample(benchmark::State& state, const char* file, int threads) {
  const std::string path = std::string(GAITOPT_EXAMPLES_DIR) + "/" + file;
  try {
    const api::GaitJob job =
        api::parseJob(api::readTextFile(path), api::ModelCatalog::load(GAITOPT_MODELS_DIR));
    timeSolve(state, job.problem, job.solver, job.start, threads, &job.sampler);
  } catch (const std::exception& e) {
    state.SkipWithError((path + ": " + e.what()).c_str());
  }
}

void registerSolve(const char* name, GaitProblem (*makeProblem)(), MinimizerType minimizer,
                   int threads = 1) {
  benchmark::RegisterBenchmark(name, solveRunning, makeProblem, minimizer, threads)
      ->Iterations(1)
      ->Repetitions(1)
      ->Unit(benchmark::kSecond)
      ->UseRealTime();
}

void registerExample(const char* name, const char* file, int threads) {
  benchmark::RegisterBenchmark(name, solveExample, file, threads)
      ->Iterations(1)
      ->Repetitions(1)
      ->Unit(benchmark::kSecond)
      ->UseRealTime();
}

}  // namespace
}  // namespace gaitopt

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  using gaitopt::MinimizerType;
  using gaitopt::testing::biped12RunningProblem;
  using gaitopt::testing::fiveLinkRunningProblem;
  gaitopt::registerSolve("BM_FiveLinkRunning_Solve/lbfgs", fiveLinkRunningProblem,
                         MinimizerType::kLbfgs);
  gaitopt::registerSolve("BM_FiveLinkRunning_Solve/cg", fiveLinkRunningProblem,
                         MinimizerType::kConjugateGradient);
  gaitopt::registerSolve("BM_Biped12Running_Solve/lbfgs", biped12RunningProblem,
                         MinimizerType::kLbfgs);
  gaitopt::registerSolve("BM_FiveLinkRunning_Solve/lbfgs_2threads", fiveLinkRunningProblem,
                         MinimizerType::kLbfgs, 2);
  gaitopt::registerSolve("BM_Biped12Running_Solve/lbfgs_2threads", biped12RunningProblem,
                         MinimizerType::kLbfgs, 2);
  gaitopt::registerExample("BM_Example_Solve/five_link_running_physical/threads:1",
                           "five_link_running_physical.json", 1);
  gaitopt::registerExample("BM_Example_Solve/five_link_running_physical/threads:2",
                           "five_link_running_physical.json", 2);
  gaitopt::registerExample("BM_Example_Solve/biped12_running_physical/threads:1",
                           "biped12_running_physical.json", 1);
  gaitopt::registerExample("BM_Example_Solve/biped12_running_physical/threads:2",
                           "biped12_running_physical.json", 2);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
