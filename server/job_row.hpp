// How a row of `jobs` becomes a JobRecord: the one place that knows the columns, shared by the
// SQLite and the PostgreSQL stores (their tables have the same columns). `Row` is a statement or
// result positioned on a row, with text(), real(), integer() and isNull() by column index.
#pragma once

#include <string>

#include "server/job_record.hpp"

namespace gaitopt::server {

// The SELECT list that readJob() reads, in its column order. An SQLite file of an older schema
// opened read-only lacks the later columns: `versioned` false selects 0 for jobs.version,
// `leased` false '' for jobs.lease_owner.
std::string jobColumns(bool versioned, bool leased);

// How a run that ended without its server (it died, or stopped renewing its lease) ends the
// job: a pending cancel is kept, not undone by a rerun; a job that has had max_attempts runs
// fails (so that a job which takes its server down cannot take every server down in turn);
// otherwise it is queued again, with `requeue_reason` in its history.
struct RunEnd {
  JobStatus status;
  std::string reason;  // of the history
  std::string error_code, error_message;
};
RunEnd interruptedRunEnd(bool cancel_requested, int attempts, int max_attempts,
                         const std::string& requeue_reason);
inline const std::string kServerStoppedReason = "re-queued: the server stopped while it ran";
inline const std::string kLeaseExpiredReason = "re-queued: its server stopped renewing its lease";

template <typename Row>
JobRecord readJob(const Row& s) {
  JobRecord r;
  r.id = s.text(0);
  r.seq = s.integer(1);
  r.status = parseJobStatus(s.text(2)).value_or(JobStatus::kFailed);
  r.spec = s.text(3);
  r.idempotency_key = s.text(4);
  r.created_at = s.real(5);
  r.started_at = s.real(6);
  r.finished_at = s.real(7);
  r.attempts = static_cast<int>(s.integer(8));
  r.cancel_requested = s.integer(9) != 0;
  r.error_code = s.text(10);
  r.error_message = s.text(11);
  r.termination = s.text(12);
  if (!s.isNull(13)) {
    r.progress = JobProgress{static_cast<int>(s.integer(13)),
                             s.real(14),
                             s.real(15),
                             s.real(16),
                             s.real(17),
                             s.real(18)};
  }
  r.has_result = s.integer(19) > 0;
  r.version = s.integer(20);
  r.server = s.text(21);
  return r;
}

}  // namespace gaitopt::server
