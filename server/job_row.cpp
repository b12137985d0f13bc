#include "server/job_row.hpp"

namespace gaitopt::server {

std::string jobColumns(bool versioned) {
  return std::string(
             "id, seq, status, spec, COALESCE(idempotency_key, ''), created_at, started_at, "
             "finished_at, attempts, cancel_requested, error_code, error_message, termination, "
             "progress_iteration, progress_energy_J, progress_objective, progress_gradient_norm, "
             "progress_residual, progress_elapsed_seconds, "
             "(SELECT COUNT(*) FROM results r WHERE r.job_id = jobs.id), ") +
         (versioned ? "version" : "0");
}

}  // namespace gaitopt::server
