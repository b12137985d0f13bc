// How a solver thread runs one stored job: the job's spec parsed once (it was validated when
// submitted; parsing builds its problem), the server's caps applied, then api::runJob. The result
// is what the store records: succeeded (converged), failed (with the solver's termination as the
// reason, and the last iterate's documents when it can be sampled) or cancelled.
#pragma once

#include <atomic>
#include <functional>
#include <memory>

#include "api/gait_job.hpp"
#include "api/model_catalog.hpp"
#include "server/job_record.hpp"

namespace gaitopt::server {

// Server-wide caps on a job's own limits: a job asking for more gets the cap.
struct JobCaps {
  int max_iterations = 5000;         // minimiser iterations
  double max_time_seconds = 3600.0;  // wall time of one solve [s]
};

using ProgressSink = std::function<void(const JobProgress&)>;
using JobExecutor = std::function<JobFinish(const JobRecord& job, const std::atomic<bool>& cancel,
                                            const ProgressSink& progress)>;

// The job's solver limits capped.
void applyCaps(const JobCaps& caps, api::GaitJob& job);

// The executor gaitoptd runs: the real solver on the bundled catalog.
JobExecutor makeSolverExecutor(std::shared_ptr<const api::ModelCatalog> catalog, JobCaps caps);

}  // namespace gaitopt::server
