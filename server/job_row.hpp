// How a row of `jobs` becomes a JobRecord: the one place that knows the columns, shared by the
// SQLite and the PostgreSQL stores (their tables have the same columns). `Row` is a statement or
// result positioned on a row, with text(), real(), integer() and isNull() by column index.
#pragma once

#include <string>

#include "server/job_record.hpp"

namespace gaitopt::server {

// The SELECT list that readJob() reads, in its column order. `versioned` false selects 0 for
// jobs.version (an SQLite file of schema version 1 opened read-only has no such column).
std::string jobColumns(bool versioned);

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
  return r;
}

}  // namespace gaitopt::server
