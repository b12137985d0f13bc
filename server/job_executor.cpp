#include "server/job_executor.hpp"

#include <algorithm>
#include <string>

#include "api/job_run.hpp"

namespace gaitopt::server {
void applyCaps(const JobCaps& caps, api::GaitJob& job) {
  job.solver.max_iterations = std::min(job.solver.max_iterations, caps.max_iterations);
  // The restoration of the guess runs within the solve's time (solveGait), so this caps it too.
  job.solver.max_time_seconds = std::min(job.solver.max_time_seconds, caps.max_time_seconds);
}

JobExecutor makeSolverExecutor(std::shared_ptr<const api::ModelCatalog> catalog, JobCaps caps) {
  return
      [catalog = std::move(catalog), caps](const JobRecord& record, const std::atomic<bool>& cancel,
                                           const ProgressSink& progress) {
        JobFinish finish;
        try {
          api::GaitJob job = api::parseJob(record.spec, *catalog);
          applyCaps(caps, job);
          api::JobRunOptions run;
          run.cancel = &cancel;
          run.progress = progress;
          api::JobOutcome outcome = api::runJob(job, run);
          const GaitSolverSummary& s = outcome.summary;
          finish.termination = toString(s.termination);  // "iteration_limit", ...
          if (s.converged()) {
            finish.status = JobStatus::kSucceeded;
          } else if (s.termination == SolverTermination::kCancelled) {
            finish.status = JobStatus::kCancelled;
            finish.error_code = "cancelled";
            finish.error_message = "cancelled by DELETE while running";
          } else {
            finish.status = JobStatus::kFailed;
            finish.error_code = finish.termination;
            finish.error_message = s.message;
          }
          if (!outcome.result_json.empty() && finish.status != JobStatus::kCancelled) {
            JobDocuments docs;
            docs.result_json = std::move(outcome.result_json);
            for (api::StepFigure& f : outcome.figures) {
              std::string name = f.file.substr(0, f.file.rfind(".svg"));
              docs.figures.emplace_back(std::move(name), std::move(f.svg));
            }
            finish.documents = std::move(docs);
          } else if (finish.status == JobStatus::kSucceeded) {
            // A converged step that cannot be sampled has no result to serve.
            finish.status = JobStatus::kFailed;
            finish.error_code = "sampling_failed";
            finish.error_message = outcome.sample_error;
          }
        } catch (const api::ApiError& e) {
          finish.status = JobStatus::kFailed;
          finish.error_code = e.code();
          finish.error_message = e.what();
        } catch (const std::exception& e) {
          finish.status = JobStatus::kFailed;
          finish.error_code = "solver_error";
          finish.error_message = e.what();
        }
        return finish;
      };
}

}  // namespace gaitopt::server
