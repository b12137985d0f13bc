// A job as gaitoptd keeps it: its submitted spec, its status, and what its run produced.
// Times are Unix time [s] (UTC); 0 means "not yet".
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/solver/solver_progress.hpp"

namespace gaitopt::server {

enum class JobStatus { kQueued, kRunning, kSucceeded, kFailed, kCancelled };

// Unix time now [s], the clock of every time here.
double unixNow();

const char* toString(JobStatus status);  // "queued", "running", ...
std::optional<JobStatus> parseJobStatus(std::string_view name);
inline bool isFinished(JobStatus s) { return s != JobStatus::kQueued && s != JobStatus::kRunning; }

// The solver's last reported iteration, stored while the job runs.
using JobProgress = SolverProgress;

struct JobRecord {
  std::string id;
  std::int64_t seq = 0;  // submission order (newest = largest)
  JobStatus status = JobStatus::kQueued;
  std::string spec;  // the submitted job JSON, as received
  std::string idempotency_key;
  double created_at = 0.0;
  double started_at = 0.0;  // of the current (or last) run
  double finished_at = 0.0;
  int attempts = 0;  // runs started; a job running when the server died runs again
  bool cancel_requested = false;
  std::string error_code;     // failed or cancelled: a machine-readable reason
  std::string error_message;  // and one for people
  std::string termination;    // the solver's termination of the finished run, if it ran
  std::optional<JobProgress> progress;
  bool has_result = false;
  std::int64_t version = 0;  // incremented by every change of the job, its result included
  std::string server;        // the id of the server that runs (or ran) its latest attempt
};

struct StatusChange {
  JobStatus status = JobStatus::kQueued;
  double at = 0.0;
  std::string reason;  // empty, or why (a restart, a cancel, a failure)
};

// What a finished run leaves: the result JSON (api/result_json.hpp) and the SVG figures
// (name without ".svg", text).
struct JobDocuments {
  std::string result_json;
  std::vector<std::pair<std::string, std::string>> figures;
};

// How a run ended, as the store records it.
struct JobFinish {
  JobStatus status = JobStatus::kSucceeded;  // succeeded, failed or cancelled
  std::string error_code;
  std::string error_message;
  std::string termination;
  std::optional<JobDocuments> documents;  // also kept for failed runs that have a last iterate
};

}  // namespace gaitopt::server
