// The PostgreSQL store's schema and queries: each JobStore method one transaction (or one
// statement). The row mapping is shared with the SQLite store (server/job_row.hpp).
#include "server/postgres_job_store.hpp"

#include <libpq-fe.h>

#include <climits>

#include "server/job_row.hpp"
#include "server/postgres_connection.hpp"

namespace gaitopt::server {
namespace {

// pg_advisory_lock keys: the migration (held by its transaction) and the one server per
// database (held by the store's session).
constexpr const char* kMigrationLock = "SELECT pg_advisory_xact_lock(7367221001)";
constexpr const char* kServerLock = "SELECT pg_try_advisory_lock(7367221002)";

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
)sql"}};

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

// The SELECTs of whole jobs rows, built once.
struct JobSelects {
  std::string by_id, by_key, list, list_by_status;
};
const JobSelects& selects() {
  static const JobSelects s = [] {
    const std::string select = "SELECT " + jobColumns(true) + " FROM jobs";
    return JobSelects{select + " WHERE id = $1", select + " WHERE idempotency_key = $1",
                      select + " WHERE seq < $1 ORDER BY seq DESC LIMIT $2",
                      select + " WHERE seq < $1 AND status = $3 ORDER BY seq DESC LIMIT $2"};
  }();
  return s;
}

// The job `select` (selects().by_id or by_key) finds for `value`.
std::optional<JobRecord> findBy(PgConnection& db, const std::string& select,
                                const std::string& value) {
  PgResult r = db.exec(select.c_str(), {value});
  if (r.rows() == 0) return std::nullopt;
  return readJob(r.row(0));
}

}  // namespace

bool isPostgresConninfo(const std::string& db) {
  if (db.rfind("postgresql://", 0) == 0 || db.rfind("postgres://", 0) == 0) return true;
  if (db.find('=') == std::string::npos) return false;
  // A keyword string: only one libpq accepts whole (a path with '=' in it is not one).
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(db.c_str(), &error);
  PQfreemem(error);
  PQconninfoFree(options);
  return options != nullptr;
}

PostgresJobStore::PostgresJobStore(const std::string& conninfo, int pool_size)
    : owner_(std::make_unique<PgConnection>(conninfo)) {
  PgResult locked = owner_->exec(kServerLock);
  if (locked.text(0) != "t")
    throw StoreError(
        "store: another gaitoptd already uses this PostgreSQL database; several servers on one "
        "database are not supported yet (each would re-queue the other's running jobs)");
  migrate(*owner_);
  pool_ = std::make_unique<PgPool>(conninfo, pool_size);
}

PostgresJobStore::~PostgresJobStore() = default;

JobRecord PostgresJobStore::insert(const JobRecord& job, bool& inserted) {
  auto db = pool_->acquire();
  PgTransaction tx(*db);
  // The unique index decides between simultaneous submissions with one key: the later one
  // waits for the first to commit, inserts nothing and reads the first's job.
  PgResult r = db->exec(
      "INSERT INTO jobs (id, status, spec, idempotency_key, created_at) "
      "VALUES ($1, 'queued', $2, $3, $4) ON CONFLICT (idempotency_key) DO NOTHING",
      {job.id, job.spec,
       job.idempotency_key.empty() ? PgParam(nullptr) : PgParam(job.idempotency_key),
       job.created_at});
  if (r.affected() == 0) {
    inserted = false;
    std::optional<JobRecord> existing = findBy(*db, selects().by_key, job.idempotency_key);
    if (!existing) throw StoreError("store: job " + job.id + " was neither inserted nor found");
    return *existing;
  }
  addHistory(*db, job.id, JobStatus::kQueued, job.created_at, "");
  JobRecord stored = *findBy(*db, selects().by_id, job.id);
  tx.commit();
  inserted = true;
  return stored;
}

std::optional<JobRecord> PostgresJobStore::find(const std::string& id) {
  auto db = pool_->acquire();
  return findBy(*db, selects().by_id, id);
}

std::optional<JobRecord> PostgresJobStore::findByIdempotencyKey(const std::string& key) {
  auto db = pool_->acquire();
  return findBy(*db, selects().by_key, key);
}

JobPage PostgresJobStore::list(std::optional<JobStatus> status, std::optional<std::int64_t> before,
                               int limit) {
  auto db = pool_->acquire();
  const std::int64_t cursor = before.value_or(INT64_MAX);
  // One more row than asked tells whether a next page exists.
  PgResult r =
      status ? db->exec(selects().list_by_status.c_str(), {cursor, limit + 1, toString(*status)})
             : db->exec(selects().list.c_str(), {cursor, limit + 1});
  JobPage page;
  for (int i = 0; i < r.rows(); ++i) page.jobs.push_back(readJob(r.row(i)));
  if (static_cast<int>(page.jobs.size()) > limit) {
    page.jobs.pop_back();
    page.next = page.jobs.back().seq;
  }
  return page;
}

std::vector<StatusChange> PostgresJobStore::history(const std::string& id) {
  auto db = pool_->acquire();
  PgResult r = db->exec(
      "SELECT status, at, reason FROM status_history WHERE job_id = $1 ORDER BY seq", {id});
  std::vector<StatusChange> out;
  for (int i = 0; i < r.rows(); ++i) {
    r.row(i);
    out.push_back({parseJobStatus(r.text(0)).value_or(JobStatus::kFailed), r.real(1), r.text(2)});
  }
  return out;
}

bool PostgresJobStore::transition(PgConnection& db, const std::string& id, JobStatus from,
                                  JobStatus to, double at, const std::string& reason) {
  PgResult r =
      db.exec("UPDATE jobs SET status = $1, version = version + 1 WHERE id = $2 AND status = $3",
              {toString(to), id, toString(from)});
  if (r.affected() == 0) return false;
  addHistory(db, id, to, at, reason);
  return true;
}

bool PostgresJobStore::markRunning(const std::string& id, double at) {
  auto db = pool_->acquire();
  PgTransaction tx(*db);
  if (!transition(*db, id, JobStatus::kQueued, JobStatus::kRunning, at, "")) return false;
  db->exec(
      "UPDATE jobs SET attempts = attempts + 1, started_at = $1, progress_iteration = NULL "
      "WHERE id = $2",
      {at, id});
  tx.commit();
  return true;
}

void PostgresJobStore::saveProgress(const std::string& id, const JobProgress& p) {
  auto db = pool_->acquire();
  db->exec(
      "UPDATE jobs SET progress_iteration = $1, progress_energy_J = $2, progress_objective = $3, "
      "progress_gradient_norm = $4, progress_residual = $5, progress_elapsed_seconds = $6, "
      "version = version + 1 WHERE id = $7 AND status = 'running'",
      {p.iteration, p.energy_J, p.objective, p.gradient_norm, p.residual, p.elapsed_seconds, id});
}

void PostgresJobStore::finish(const std::string& id, const JobFinish& f, double at) {
  auto db = pool_->acquire();
  PgTransaction tx(*db);
  const std::string reason = f.error_code.empty() ? "" : f.error_code + ": " + f.error_message;
  if (!transition(*db, id, JobStatus::kRunning, f.status, at, reason))
    throw StoreError("store: job " + id + " is not running");
  db->exec(
      "UPDATE jobs SET finished_at = $1, error_code = $2, error_message = $3, termination = $4 "
      "WHERE id = $5",
      {at, f.error_code, f.error_message, f.termination, id});
  if (f.documents) {
    db->exec(
        "INSERT INTO results (job_id, result_json) VALUES ($1, $2) "
        "ON CONFLICT (job_id) DO UPDATE SET result_json = EXCLUDED.result_json",
        {id, f.documents->result_json});
    for (const auto& [name, svg] : f.documents->figures)
      db->exec(
          "INSERT INTO figures (job_id, name, svg) VALUES ($1, $2, $3) "
          "ON CONFLICT (job_id, name) DO UPDATE SET svg = EXCLUDED.svg",
          {id, name, svg});
  }
  tx.commit();
}

bool PostgresJobStore::cancelQueued(const std::string& id, double at) {
  auto db = pool_->acquire();
  PgTransaction tx(*db);
  if (!transition(*db, id, JobStatus::kQueued, JobStatus::kCancelled, at, "cancelled while queued"))
    return false;
  db->exec(
      "UPDATE jobs SET cancel_requested = 1, finished_at = $1, error_code = 'cancelled', "
      "error_message = 'cancelled by DELETE while queued' WHERE id = $2",
      {at, id});
  tx.commit();
  return true;
}

void PostgresJobStore::requestCancel(const std::string& id) {
  auto db = pool_->acquire();
  db->exec("UPDATE jobs SET cancel_requested = 1, version = version + 1 WHERE id = $1", {id});
}

void PostgresJobStore::requeue(const std::string& id, double at, const std::string& reason) {
  auto db = pool_->acquire();
  PgTransaction tx(*db);
  transition(*db, id, JobStatus::kRunning, JobStatus::kQueued, at, reason);
  tx.commit();
}

std::vector<std::string> PostgresJobStore::recover(double at) {
  auto db = pool_->acquire();
  PgTransaction tx(*db);
  PgResult running =
      db->exec("SELECT id, cancel_requested FROM jobs WHERE status = 'running' ORDER BY seq");
  for (int i = 0; i < running.rows(); ++i) {
    running.row(i);
    const std::string id = running.text(0);
    if (running.integer(1) == 0) {
      transition(*db, id, JobStatus::kRunning, JobStatus::kQueued, at,
                 "re-queued: the server stopped while it ran");
      continue;
    }
    // A cancel the user asked for is kept, not undone by a rerun.
    transition(*db, id, JobStatus::kRunning, JobStatus::kCancelled, at,
               "cancelled: the server stopped while the cancel was pending");
    db->exec(
        "UPDATE jobs SET finished_at = $1, error_code = 'cancelled', "
        "error_message = 'cancelled by DELETE while running' WHERE id = $2",
        {at, id});
  }
  PgResult queued = db->exec("SELECT id FROM jobs WHERE status = 'queued' ORDER BY seq");
  std::vector<std::string> ids;
  for (int i = 0; i < queued.rows(); ++i) ids.push_back(queued.row(i).text(0));
  tx.commit();
  return ids;
}

std::optional<std::string> PostgresJobStore::result(const std::string& id) {
  auto db = pool_->acquire();
  PgResult r = db->exec("SELECT result_json FROM results WHERE job_id = $1", {id});
  if (r.rows() == 0) return std::nullopt;
  return r.text(0);
}

std::optional<std::string> PostgresJobStore::figure(const std::string& id,
                                                    const std::string& name) {
  auto db = pool_->acquire();
  PgResult r = db->exec("SELECT svg FROM figures WHERE job_id = $1 AND name = $2", {id, name});
  if (r.rows() == 0) return std::nullopt;
  return r.text(0);
}

std::vector<std::string> PostgresJobStore::figureNames(const std::string& id) {
  auto db = pool_->acquire();
  PgResult r = db->exec("SELECT name FROM figures WHERE job_id = $1 ORDER BY seq", {id});
  std::vector<std::string> out;
  for (int i = 0; i < r.rows(); ++i) out.push_back(r.row(i).text(0));
  return out;
}

}  // namespace gaitopt::server
