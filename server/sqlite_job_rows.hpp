// The store's tables (server/sqlite_job_store) and how a row of `jobs` becomes a JobRecord:
// the one place that knows the columns, so the queries select them by name only here.
#pragma once

#include "server/job_record.hpp"
#include "server/sqlite_statement.hpp"

namespace gaitopt::server {

// CREATE TABLE IF NOT EXISTS for jobs, status_history, results and figures, with their
// indexes: run at every open, so a new file gets them and an existing one is left as it is.
extern const char* const kJobSchema;

// The SELECT list that readJob() reads, in its column order.
extern const char* const kJobColumns;

// The JobRecord of the current row of a statement that selected kJobColumns.
JobRecord readJob(const Statement& s);

}  // namespace gaitopt::server
