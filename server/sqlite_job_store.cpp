#include "server/sqlite_job_store.hpp"

#include <sqlite3.h>

#include <utility>

namespace gaitopt::server {
namespace {

constexpr const char* kSchema = R"sql(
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

constexpr const char* kJobColumns =
    "id, seq, status, spec, COALESCE(idempotency_key, ''), created_at, started_at, finished_at, "
    "attempts, cancel_requested, error_code, error_message, termination, progress_iteration, "
    "progress_energy_J, progress_objective, progress_gradient_norm, progress_residual, "
    "progress_elapsed_seconds, (SELECT COUNT(*) FROM results r WHERE r.job_id = jobs.id)";

// A prepared statement, finalised on scope exit; bind() counts the parameters from 1.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK)
      throw StoreError(std::string("store: cannot prepare statement: ") + sqlite3_errmsg(db));
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(const std::string& v) {
    check(sqlite3_bind_text(stmt_, ++n_, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Statement& bind(const char* v) { return bind(std::string(v)); }
  Statement& bind(double v) {
    check(sqlite3_bind_double(stmt_, ++n_, v));
    return *this;
  }
  Statement& bind(std::int64_t v) {
    check(sqlite3_bind_int64(stmt_, ++n_, v));
    return *this;
  }
  Statement& bind(int v) { return bind(static_cast<std::int64_t>(v)); }
  Statement& bindNull() {
    check(sqlite3_bind_null(stmt_, ++n_));
    return *this;
  }
  // True while a row is available.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw StoreError(std::string("store: ") + sqlite3_errmsg(db_));
  }
  std::string text(int col) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
    return p == nullptr ? std::string() : std::string(p, sqlite3_column_bytes(stmt_, col));
  }
  double real(int col) const { return sqlite3_column_double(stmt_, col); }
  std::int64_t integer(int col) const { return sqlite3_column_int64(stmt_, col); }
  bool isNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) throw StoreError(std::string("store: bind: ") + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  int n_ = 0;
};

JobRecord readJob(const Statement& s) {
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
  return r;
}

// BEGIN IMMEDIATE ... COMMIT, rolled back unless commit() ran.
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) { run("BEGIN IMMEDIATE"); }
  ~Transaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  void commit() {
    run("COMMIT");
    done_ = true;
  }

 private:
  void run(const char* sql) {
    char* error = nullptr;
    if (sqlite3_exec(db_, sql, nullptr, nullptr, &error) != SQLITE_OK) {
      const std::string message = error != nullptr ? error : "unknown error";
      sqlite3_free(error);
      throw StoreError(std::string("store: ") + sql + ": " + message);
    }
  }
  sqlite3* db_;
  bool done_ = false;
};

void addHistory(sqlite3* db, const std::string& id, JobStatus status, double at,
                const std::string& reason) {
  Statement s(db, "INSERT INTO status_history (job_id, status, at, reason) VALUES (?, ?, ?, ?)");
  s.bind(id).bind(toString(status)).bind(at).bind(reason).step();
}

}  // namespace

SqliteJobStore::SqliteJobStore(const std::string& path) : path_(path) {
  if (sqlite3_open_v2(path.c_str(), &db_,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string message = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw StoreError("store: cannot open database " + path + ": " + message);
  }
  try {
    sqlite3_busy_timeout(db_, 5000);
    exec("PRAGMA journal_mode = WAL");
    exec("PRAGMA synchronous = FULL");
    exec("PRAGMA foreign_keys = ON");
    exec(kSchema);
  } catch (...) {
    sqlite3_close(db_);
    throw;
  }
}

SqliteJobStore::~SqliteJobStore() { sqlite3_close(db_); }

void SqliteJobStore::exec(const char* sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error != nullptr ? error : "unknown error";
    sqlite3_free(error);
    throw StoreError("store " + path_ + ": " + message);
  }
}

std::optional<JobRecord> SqliteJobStore::findLocked(const char* column, const std::string& value) {
  Statement s(
      db_, (std::string("SELECT ") + kJobColumns + " FROM jobs WHERE " + column + " = ?").c_str());
  s.bind(value);
  if (!s.step()) return std::nullopt;
  return readJob(s);
}

JobRecord SqliteJobStore::insert(const JobRecord& job, bool& inserted) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(db_);
  if (!job.idempotency_key.empty()) {
    if (auto existing = findLocked("idempotency_key", job.idempotency_key)) {
      inserted = false;
      return *existing;
    }
  }
  {
    Statement s(db_,
                "INSERT INTO jobs (id, status, spec, idempotency_key, created_at) "
                "VALUES (?, 'queued', ?, ?, ?)");
    s.bind(job.id).bind(job.spec);
    if (job.idempotency_key.empty()) {
      s.bindNull();
    } else {
      s.bind(job.idempotency_key);
    }
    s.bind(job.created_at).step();
  }
  addHistory(db_, job.id, JobStatus::kQueued, job.created_at, "");
  JobRecord stored = *findLocked("id", job.id);
  tx.commit();
  inserted = true;
  return stored;
}

std::optional<JobRecord> SqliteJobStore::find(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  return findLocked("id", id);
}

std::optional<JobRecord> SqliteJobStore::findByIdempotencyKey(const std::string& key) {
  std::lock_guard<std::mutex> lock(mutex_);
  return findLocked("idempotency_key", key);
}

JobPage SqliteJobStore::list(std::optional<JobStatus> status, std::optional<std::int64_t> before,
                             int limit) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string sql = std::string("SELECT ") + kJobColumns + " FROM jobs WHERE seq < ?";
  if (status) sql += " AND status = ?";
  sql += " ORDER BY seq DESC LIMIT ?";
  Statement s(db_, sql.c_str());
  s.bind(before.value_or(INT64_MAX));
  if (status) s.bind(toString(*status));
  s.bind(limit + 1);  // one more tells whether a next page exists
  JobPage page;
  while (s.step()) page.jobs.push_back(readJob(s));
  if (static_cast<int>(page.jobs.size()) > limit) {
    page.jobs.pop_back();
    page.next = page.jobs.back().seq;
  }
  return page;
}

std::vector<StatusChange> SqliteJobStore::history(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement s(db_, "SELECT status, at, reason FROM status_history WHERE job_id = ? ORDER BY rowid");
  s.bind(id);
  std::vector<StatusChange> out;
  while (s.step())
    out.push_back({parseJobStatus(s.text(0)).value_or(JobStatus::kFailed), s.real(1), s.text(2)});
  return out;
}

bool SqliteJobStore::transition(const std::string& id, JobStatus from, JobStatus to, double at,
                                const std::string& reason) {
  Statement s(db_, "UPDATE jobs SET status = ? WHERE id = ? AND status = ?");
  s.bind(toString(to)).bind(id).bind(toString(from)).step();
  if (sqlite3_changes(db_) == 0) return false;
  addHistory(db_, id, to, at, reason);
  return true;
}

bool SqliteJobStore::markRunning(const std::string& id, double at) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(db_);
  if (!transition(id, JobStatus::kQueued, JobStatus::kRunning, at, "")) return false;
  Statement s(db_,
              "UPDATE jobs SET attempts = attempts + 1, started_at = ?, progress_iteration = NULL "
              "WHERE id = ?");
  s.bind(at).bind(id).step();
  tx.commit();
  return true;
}

void SqliteJobStore::saveProgress(const std::string& id, const JobProgress& p) {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement s(db_,
              "UPDATE jobs SET progress_iteration = ?, progress_energy_J = ?, "
              "progress_objective = ?, progress_gradient_norm = ?, progress_residual = ?, "
              "progress_elapsed_seconds = ? WHERE id = ? AND status = 'running'");
  s.bind(p.iteration)
      .bind(p.energy_J)
      .bind(p.objective)
      .bind(p.gradient_norm)
      .bind(p.residual)
      .bind(p.elapsed_seconds)
      .bind(id)
      .step();
}

void SqliteJobStore::finish(const std::string& id, const JobFinish& f, double at) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(db_);
  const std::string reason = f.error_code.empty() ? "" : f.error_code + ": " + f.error_message;
  if (!transition(id, JobStatus::kRunning, f.status, at, reason))
    throw StoreError("store: job " + id + " is not running");
  {
    Statement s(db_,
                "UPDATE jobs SET finished_at = ?, error_code = ?, error_message = ?, "
                "termination = ? WHERE id = ?");
    s.bind(at).bind(f.error_code).bind(f.error_message).bind(f.termination).bind(id).step();
  }
  if (f.documents) {
    Statement r(db_, "INSERT OR REPLACE INTO results (job_id, result_json) VALUES (?, ?)");
    r.bind(id).bind(f.documents->result_json).step();
    for (const auto& [name, svg] : f.documents->figures) {
      Statement s(db_, "INSERT OR REPLACE INTO figures (job_id, name, svg) VALUES (?, ?, ?)");
      s.bind(id).bind(name).bind(svg).step();
    }
  }
  tx.commit();
}

bool SqliteJobStore::cancelQueued(const std::string& id, double at) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(db_);
  if (!transition(id, JobStatus::kQueued, JobStatus::kCancelled, at, "cancelled while queued"))
    return false;
  Statement s(db_,
              "UPDATE jobs SET cancel_requested = 1, finished_at = ?, error_code = 'cancelled', "
              "error_message = 'cancelled by DELETE while queued' WHERE id = ?");
  s.bind(at).bind(id).step();
  tx.commit();
  return true;
}

void SqliteJobStore::requestCancel(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement s(db_, "UPDATE jobs SET cancel_requested = 1 WHERE id = ?");
  s.bind(id).step();
}

void SqliteJobStore::requeue(const std::string& id, double at, const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(db_);
  transition(id, JobStatus::kRunning, JobStatus::kQueued, at, reason);
  tx.commit();
}

std::vector<std::string> SqliteJobStore::recover(double at) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(db_);
  std::vector<std::pair<std::string, bool>> running;  // id, cancel requested
  {
    Statement s(db_, "SELECT id, cancel_requested FROM jobs WHERE status = 'running' ORDER BY seq");
    while (s.step()) running.emplace_back(s.text(0), s.integer(1) != 0);
  }
  for (const auto& [id, cancel] : running) {
    if (!cancel) {
      transition(id, JobStatus::kRunning, JobStatus::kQueued, at,
                 "re-queued: the server stopped while it ran");
      continue;
    }
    // A cancel the user asked for is kept, not undone by a rerun.
    transition(id, JobStatus::kRunning, JobStatus::kCancelled, at,
               "cancelled: the server stopped while the cancel was pending");
    Statement s(db_,
                "UPDATE jobs SET finished_at = ?, error_code = 'cancelled', "
                "error_message = 'cancelled by DELETE while running' WHERE id = ?");
    s.bind(at).bind(id).step();
  }
  std::vector<std::string> queued;
  {
    Statement s(db_, "SELECT id FROM jobs WHERE status = 'queued' ORDER BY seq");
    while (s.step()) queued.push_back(s.text(0));
  }
  tx.commit();
  return queued;
}

std::optional<std::string> SqliteJobStore::result(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement s(db_, "SELECT result_json FROM results WHERE job_id = ?");
  s.bind(id);
  if (!s.step()) return std::nullopt;
  return s.text(0);
}

std::optional<std::string> SqliteJobStore::figure(const std::string& id, const std::string& name) {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement s(db_, "SELECT svg FROM figures WHERE job_id = ? AND name = ?");
  s.bind(id).bind(name);
  if (!s.step()) return std::nullopt;
  return s.text(0);
}

std::vector<std::string> SqliteJobStore::figureNames(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement s(db_, "SELECT name FROM figures WHERE job_id = ? ORDER BY rowid");
  s.bind(id);
  std::vector<std::string> out;
  while (s.step()) out.push_back(s.text(0));
  return out;
}

}  // namespace gaitopt::server
