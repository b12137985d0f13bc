#include "api/job_run.hpp"

#include <cstdio>

#include "api/result_json.hpp"
#include "core/result/step_sampler.hpp"

namespace gaitopt::api {

std::string figureTitle(const GaitJob& job) {
  char title[200];
  std::snprintf(title, sizeof(title), "%s, S = %g m, T = %g s, %s", job.model.model->name.c_str(),
                job.stride, job.period, costTypeName(job.solver.cost.type));
  return title;
}

JobOutcome runJob(const GaitJob& job, const JobRunOptions& options) {
  JobOutcome out;
  out.problem = makeProblem(job);
  out.solution = initialGuess(job, out.problem);
  GaitSolverOptions solver = job.solver;
  solver.cancel = options.cancel;
  if (options.progress) {
    solver.callback = [&](const SolverProgress& p) {
      options.progress(p);
      return true;
    };
  }
  try {
    out.summary = solveGait(out.problem, solver, out.solution);
  } catch (const ProblemError& e) {
    // The job was validated when parsed, so this is a solver option or the warm start that the
    // solver itself rejects; its message already starts with the field.
    const std::string field = e.field() == "solution" ? "initial_guess" : "solver." + e.field();
    throw ApiError("invalid_job", field, field + ": " + e.what());
  }
  try {
    StepSamplerOptions sampler;
    sampler.samples = job.samples;
    sampler.integration_tolerance = job.solver.integration_tolerance;
    sampler.friction_coefficient = job.solver.physical.friction_coefficient;
    out.step = sampleStep(out.problem, out.solution, sampler);
  } catch (const std::exception& e) {
    out.sample_error = e.what();
    return out;
  }
  out.result_json = writeResultJson(job, out.problem, *out.step, out.summary, out.solution);
  if (options.figures)
    out.figures = stepFigures(out.problem, *out.step, job.model.mirror, figureTitle(job));
  return out;
}

}  // namespace gaitopt::api
