// The PostgreSQL store's schema, its migrations and the queries both of its files share.
#include "server/postgres_job_rows.hpp"

#include <iterator>

#include "server/job_row.hpp"

namespace gaitopt::server {
namespace {

// The pg_advisory_lock key of the migration, held by its transaction: servers starting at once
// migrate the schema once.
constexpr const char* kMigrationLock = "SELECT pg_advisory_xact_lock(7367221001)";

// schema_migrations records each version applied; version 1 is the SQLite store's schema 2,
// in PostgreSQL's types.
struct Migration {
  int version;
  const char* sql;
};
constexpr Migration kMigrations[] = {{1, R"sql(
CREATE TABLE jobs (
  seq              BIGSERIAL PRIMARY KEY,
  id               TEXT NOT NULL UNIQUE,
  status           TEXT NOT NULL,
  spec             TEXT NOT NULL,
  idempotency_key  TEXT UNIQUE,
  created_at       DOUBLE PRECISION NOT NULL,
  started_at       DOUBLE PRECISION NOT NULL DEFAULT 0,
  finished_at      DOUBLE PRECISION NOT NULL DEFAULT 0,
  attempts         INTEGER NOT NULL DEFAULT 0,
  cancel_requested INTEGER NOT NULL DEFAULT 0,
  error_code       TEXT NOT NULL DEFAULT '',
  error_message    TEXT NOT NULL DEFAULT '',
  termination      TEXT NOT NULL DEFAULT '',
  progress_iteration INTEGER,
  progress_energy_J  DOUBLE PRECISION,
  progress_objective DOUBLE PRECISION,
  progress_gradient_norm DOUBLE PRECISION,
  progress_residual  DOUBLE PRECISION,
  progress_elapsed_seconds DOUBLE PRECISION,
  version          BIGINT NOT NULL DEFAULT 0
);
CREATE INDEX jobs_by_status ON jobs (status, seq);
CREATE TABLE status_history (
  seq    BIGSERIAL PRIMARY KEY,
  job_id TEXT NOT NULL REFERENCES jobs (id),
  status TEXT NOT NULL,
  at     DOUBLE PRECISION NOT NULL,
  reason TEXT NOT NULL DEFAULT ''
);
CREATE INDEX status_history_by_job ON status_history (job_id, seq);
CREATE TABLE results (
  job_id      TEXT PRIMARY KEY REFERENCES jobs (id),
  result_json TEXT NOT NULL
);
CREATE TABLE figures (
  seq    BIGSERIAL,
  job_id TEXT NOT NULL REFERENCES jobs (id),
  name   TEXT NOT NULL,
  svg    TEXT NOT NULL,
  PRIMARY KEY (job_id, name)
);
)sql"},
                                     // The lease of a running job (the SQLite store's schema 3).
                                     {2, R"sql(
ALTER TABLE jobs ADD COLUMN lease_owner TEXT NOT NULL DEFAULT '';
ALTER TABLE jobs ADD COLUMN lease_until DOUBLE PRECISION NOT NULL DEFAULT 0;
CREATE INDEX jobs_running_by_lease ON jobs (lease_until) WHERE status = 'running';
)sql"}};

}  // namespace

void migrate(PgConnection& db) {
  PgTransaction tx(db);
  db.command(kMigrationLock);
  db.command(
      "CREATE TABLE IF NOT EXISTS schema_migrations (version INTEGER PRIMARY KEY, "
      "applied_at TIMESTAMPTZ NOT NULL DEFAULT now())");
  PgResult applied = db.exec("SELECT COALESCE(MAX(version), 0) FROM schema_migrations");
  const std::int64_t version = applied.integer(0);
  const int latest = kMigrations[std::size(kMigrations) - 1].version;
  if (version > latest)
    throw StoreError("store: the database has schema version " + std::to_string(version) +
                     ", newer than this gaitoptd's " + std::to_string(latest));
  for (const Migration& m : kMigrations) {
    if (m.version <= version) continue;
    db.command(m.sql);
    db.exec("INSERT INTO schema_migrations (version) VALUES ($1)", {m.version});
  }
  tx.commit();
}

void addHistory(PgConnection& db, const std::string& id, JobStatus status, double at,
                const std::string& reason) {
  db.exec("INSERT INTO status_history (job_id, status, at, reason) VALUES ($1, $2, $3, $4)",
          {id, toString(status), at, reason});
}

const JobSelects& selects() {
  static const JobSelects s = [] {
    const std::string select = "SELECT " + jobColumns(true, true) + " FROM jobs";
    return JobSelects{select + " WHERE id = $1", select + " WHERE idempotency_key = $1",
                      select + " WHERE seq < $1 ORDER BY seq DESC LIMIT $2",
                      select + " WHERE seq < $1 AND status = $3 ORDER BY seq DESC LIMIT $2"};
  }();
  return s;
}

std::optional<JobRecord> findBy(PgConnection& db, const std::string& select,
                                const std::string& value) {
  PgResult r = db.exec(select.c_str(), {value});
  if (r.rows() == 0) return std::nullopt;
  return readJob(r.row(0));
}

}  // namespace gaitopt::server
