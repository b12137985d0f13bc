// The store's tables (server/sqlite_job_store) and how a row of `jobs` becomes a JobRecord:
// the one place that knows the columns, so the queries select them by name only here.
#pragma once

#include "server/job_record.hpp"
#include "server/sqlite_statement.hpp"

namespace gaitopt::server {

// The schema's version that this build writes (SQLite's user_version of the file).
constexpr int kSchemaVersion = 2;

// Brings the database's tables up to kSchemaVersion in one immediate transaction, so servers
// that start at once on one file migrate it once: version 1 created jobs, status_history,
// results and figures; version 2 added jobs.version. A file of a newer version than this
// build's is refused (StoreError), not written.
void migrateSchema(Connection& db, const std::string& path);

// The file's schema version (0 for one made before versions were recorded).
int schemaVersion(Connection& db);

// The SELECT list that readJob() reads, in its column order. A read-only file of schema
// version 1 has no jobs.version: `versioned` false selects 0, the version of a job that never
// changes.
std::string jobColumns(bool versioned);

// The JobRecord of the current row of a statement that selected kJobColumns.
JobRecord readJob(const Statement& s);

}  // namespace gaitopt::server
