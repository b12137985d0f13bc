#include "api/job_run.hpp"

#include <cstdio>

#include "api/phase_thread.hpp"
#include "api/result_json.hpp"
#include "core/result/step_sampler.hpp"

namespace gaitopt::api {

std::string figureTitle(const GaitJob& job) {
  char title[200];
  std::snprintf(title, sizeof(title), "%s, S = %g m, T = %g s, %s", job.model.model->name.c_str(),
                job.problem.stride, job.problem.period, costTypeName(job.solver.cost.type));
  return title;
}

JobOutcome runJob(const GaitJob& job, const JobRunOptions& options) {
  JobOutcome out;
  out.solution = job.start;
  GaitSolverOptions solver = job.solver;
  solver.cancel = options.cancel;
  std::optional<PhaseThread> phase_thread;
  if (job.threads == 2) solver.phase_executor = &phase_thread.emplace();
  if (options.progress) {
    solver.callback = [&](const SolverProgress& p) {
      options.progress(p);
      return true;
    };
  }
  out.summary = solveGait(job.problem, solver, out.solution);
  try {
    out.step = sampleStep(job.problem, out.solution, job.sampler);
  } catch (const std::exception& e) {
    out.sample_error = e.what();
    return out;
  }
  out.result_json = writeResultJson(job, *out.step, out.summary, out.solution);
  if (options.figures)
    out.figures = stepFigures(job.problem, *out.step, job.model.mirror, figureTitle(job));
  return out;
}

}  // namespace gaitopt::api
