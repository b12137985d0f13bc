#include "server/job_row.hpp"

namespace gaitopt::server {

std::string jobColumns(bool versioned, bool leased) {
  return std::string(
             "id, seq, status, spec, COALESCE(idempotency_key, ''), created_at, started_at, "
             "finished_at, attempts, cancel_requested, error_code, error_message, termination, "
             "progress_iteration, progress_energy_J, progress_objective, progress_gradient_norm, "
             "progress_residual, progress_elapsed_seconds, "
             "(SELECT COUNT(*) FROM results r WHERE r.job_id = jobs.id), ") +
         (versioned ? "version" : "0") + (leased ? ", lease_owner" : ", ''");
}

RunEnd interruptedRunEnd(bool cancel_requested, int attempts, int max_attempts,
                         const std::string& requeue_reason) {
  if (cancel_requested)
    return {JobStatus::kCancelled, "cancelled: the server stopped while the cancel was pending",
            "cancelled", "cancelled by DELETE while running"};
  if (attempts >= max_attempts) {
    std::string message = "its server stopped during each of its " + std::to_string(attempts) +
                          " runs (--max-attempts " + std::to_string(max_attempts) + ")";
    return {JobStatus::kFailed, "attempts_exhausted: " + message, "attempts_exhausted", message};
  }
  return {JobStatus::kQueued, requeue_reason, "", ""};
}

}  // namespace gaitopt::server
