// The SQLite store's tables (server/sqlite_job_store) and their migrations; the row mapping
// both stores share is server/job_row.hpp.
#pragma once

#include "server/job_row.hpp"
#include "server/sqlite_statement.hpp"

namespace gaitopt::server {

// The schema's version that this build writes (SQLite's user_version of the file).
constexpr int kSchemaVersion = 3;

// Brings the database's tables up to kSchemaVersion in one immediate transaction, so servers
// that start at once on one file migrate it once: version 1 created jobs, status_history,
// results and figures; version 2 added jobs.version; version 3 the lease (jobs.lease_owner,
// jobs.lease_until). A file of a newer version than this
// build's is refused (StoreError), not written.
void migrateSchema(Connection& db, const std::string& path);

// Appends a status change to the job's history.
void addHistory(Connection& db, const std::string& id, JobStatus status, double at,
                const std::string& reason);

// The job `select` (one of the store's prebuilt SELECTs with one parameter) finds for `value`.
std::optional<JobRecord> findBy(Connection& db, const std::string& select,
                                const std::string& value);

// The file's schema version (0 for one made before versions were recorded).
int schemaVersion(Connection& db);

}  // namespace gaitopt::server
