#include "server/sqlite_job_rows.hpp"

namespace gaitopt::server {
namespace {

// Version 1: written with IF NOT EXISTS, as files made before versions were recorded
// (user_version 0) already have these tables.
const char* const kSchemaV1 = R"sql(
CREATE TABLE IF NOT EXISTS jobs (
  seq              INTEGER PRIMARY KEY AUTOINCREMENT,
  id               TEXT NOT NULL UNIQUE,
  status           TEXT NOT NULL,
  spec             TEXT NOT NULL,
  idempotency_key  TEXT UNIQUE,
  created_at       REAL NOT NULL,
  started_at       REAL NOT NULL DEFAULT 0,
  finished_at      REAL NOT NULL DEFAULT 0,
  attempts         INTEGER NOT NULL DEFAULT 0,
  cancel_requested INTEGER NOT NULL DEFAULT 0,
  error_code       TEXT NOT NULL DEFAULT '',
  error_message    TEXT NOT NULL DEFAULT '',
  termination      TEXT NOT NULL DEFAULT '',
  progress_iteration INTEGER,
  progress_energy_J  REAL,
  progress_objective REAL,
  progress_gradient_norm REAL,
  progress_residual  REAL,
  progress_elapsed_seconds REAL
);
CREATE INDEX IF NOT EXISTS jobs_by_status ON jobs (status, seq);
CREATE TABLE IF NOT EXISTS status_history (
  job_id TEXT NOT NULL REFERENCES jobs (id),
  status TEXT NOT NULL,
  at     REAL NOT NULL,
  reason TEXT NOT NULL DEFAULT ''
);
CREATE INDEX IF NOT EXISTS status_history_by_job ON status_history (job_id);
CREATE TABLE IF NOT EXISTS results (
  job_id      TEXT PRIMARY KEY REFERENCES jobs (id),
  result_json TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS figures (
  job_id TEXT NOT NULL REFERENCES jobs (id),
  name   TEXT NOT NULL,
  svg    TEXT NOT NULL,
  PRIMARY KEY (job_id, name)
);
)sql";

// Version 2: a counter that every change of a job's row (and so of its history, result and
// figures, which change with it) increments, so a reader can tell a document it rendered
// before is still current.
const char* const kSchemaV2 = "ALTER TABLE jobs ADD COLUMN version INTEGER NOT NULL DEFAULT 0";

// Version 3: the lease of a running job, by which the server running it holds it: its id and
// until when (Unix time [s]).
const char* const kSchemaV3 =
    "ALTER TABLE jobs ADD COLUMN lease_owner TEXT NOT NULL DEFAULT '';"
    "ALTER TABLE jobs ADD COLUMN lease_until REAL NOT NULL DEFAULT 0";

}  // namespace

void addHistory(Connection& db, const std::string& id, JobStatus status, double at,
                const std::string& reason) {
  Statement s(db, "INSERT INTO status_history (job_id, status, at, reason) VALUES (?, ?, ?, ?)");
  s.bind(id).bind(toString(status)).bind(at).bind(reason).step();
}

std::optional<JobRecord> findBy(Connection& db, const std::string& select,
                                const std::string& value) {
  Statement s(db, select.c_str());
  s.bind(value);
  if (!s.step()) return std::nullopt;
  return readJob(s);
}

int schemaVersion(Connection& db) {
  Statement s(db, "PRAGMA user_version");
  return s.step() ? static_cast<int>(s.integer(0)) : 0;
}

void migrateSchema(Connection& db, const std::string& path) {
  Transaction tx(db);
  const int version = schemaVersion(db);
  if (version > kSchemaVersion)
    throw StoreError("store: " + path + " has schema version " + std::to_string(version) +
                     ", newer than this gaitoptd's " + std::to_string(kSchemaVersion));
  if (version == kSchemaVersion) return;  // rolled back: nothing was written
  if (version < 1) db.exec(kSchemaV1, path);
  if (version < 2) db.exec(kSchemaV2, path);
  if (version < 3) db.exec(kSchemaV3, path);
  db.exec(("PRAGMA user_version = " + std::to_string(kSchemaVersion)).c_str(), path);
  tx.commit();
}

}  // namespace gaitopt::server
