// Running a parsed job to its result documents: the solve, the sampled step, the result JSON
// and the SVG figures. One function for the two places jobs run: `gaitopt solve` (in the
// user's process) and gaitoptd's solver threads.
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "api/gait_job.hpp"
#include "api/step_figures.hpp"
#include "core/result/step_result.hpp"
#include "core/solver/gait_solver.hpp"

namespace gaitopt::api {

struct JobRunOptions {
  const std::atomic<bool>* cancel = nullptr;            // honoured within about a second
  std::function<void(const SolverProgress&)> progress;  // after every solver iteration
  bool figures = true;                                  // also draw the SVG figures
};

struct JobOutcome {
  GaitSolverSummary summary;
  GaitSolution solution;  // the last iterate (converged or not)
  // The sampled step and its documents; empty (with `sample_error` saying why) when the last
  // iterate cannot be sampled, e.g. after a divergence.
  std::optional<StepResult> step;
  std::string sample_error;
  std::string result_json;          // api/result_json.hpp
  std::vector<StepFigure> figures;  // api/step_figures.hpp, when JobRunOptions::figures
};

// Solves `job` (as parseJob made it) from its start. A failure of the solve (std::exception)
// propagates; a non-converged solve is not an error: its summary says why it stopped.
JobOutcome runJob(const GaitJob& job, const JobRunOptions& options);

// The figures' title: "model, S = .. m, T = .. s, cost".
std::string figureTitle(const GaitJob& job);

}  // namespace gaitopt::api
