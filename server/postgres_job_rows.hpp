// The PostgreSQL store's tables (server/postgres_job_store) and the queries its two files
// share; the row mapping both stores share is server/job_row.hpp.
#pragma once

#include <optional>
#include <string>

#include "server/job_record.hpp"
#include "server/postgres_connection.hpp"

namespace gaitopt::server {

// The channel of the store's notifications: "submitted" (a job was queued) and "cancel ID".
inline constexpr const char* kJobsChannel = "gaitopt_jobs";

// Creates or migrates the schema in one transaction under an advisory lock, recording each
// version applied in schema_migrations: version 1 created jobs, status_history, results and
// figures, version 2 the lease (jobs.lease_owner, jobs.lease_until). A database of a newer
// version than this build's is refused (StoreError), not written.
void migrate(PgConnection& db);

// Appends a status change to the job's history.
void addHistory(PgConnection& db, const std::string& id, JobStatus status, double at,
                const std::string& reason);

// The SELECTs of whole jobs rows, built once.
struct JobSelects {
  std::string by_id, by_key, list, list_by_status;
};
const JobSelects& selects();

// The job `select` (selects().by_id or by_key) finds for `value`.
std::optional<JobRecord> findBy(PgConnection& db, const std::string& select,
                                const std::string& value);

}  // namespace gaitopt::server
