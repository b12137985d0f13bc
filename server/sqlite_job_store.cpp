// The store's queries: each JobStore method one transaction. The tables and the row mapping
// are in sqlite_job_rows, the statement and transaction wrappers in sqlite_statement.
#include "server/sqlite_job_store.hpp"

#include <sqlite3.h>

#include <cstdio>
#include <utility>

#include "server/sqlite_job_rows.hpp"
#include "server/sqlite_statement.hpp"

namespace gaitopt::server {
namespace {

void addHistory(sqlite3* db, const std::string& id, JobStatus status, double at,
                const std::string& reason) {
  Statement s(db, "INSERT INTO status_history (job_id, status, at, reason) VALUES (?, ?, ?, ?)");
  s.bind(id).bind(toString(status)).bind(at).bind(reason).step();
}

// file:PATH?immutable=1, with the characters a URI gives a meaning escaped.
std::string immutableUri(const std::string& path) {
  std::string uri = "file:";
  for (const char c : path) {
    if (c == '%' || c == '?' || c == '#') {
      char escaped[4];
      std::snprintf(escaped, sizeof(escaped), "%%%02X", static_cast<unsigned char>(c));
      uri += escaped;
    } else {
      uri += c;
    }
  }
  return uri + "?immutable=1";
}

}  // namespace

SqliteJobStore::SqliteJobStore(const std::string& path) : path_(path) {
  int rc =
      sqlite3_open_v2(path.c_str(), &db_,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr);
  if (rc == SQLITE_OK) {
    sqlite3_busy_timeout(db_, 5000);
    rc = sqlite3_exec(db_, "PRAGMA journal_mode = WAL", nullptr, nullptr, nullptr);
  }
  read_only_ = rc == SQLITE_OK && sqlite3_db_readonly(db_, "main") == 1;
  if ((rc & 0xff) == SQLITE_CANTOPEN || (rc & 0xff) == SQLITE_READONLY) {
    // A WAL database on a read-only medium cannot be opened for reading either, since its
    // shared-memory file cannot be made: it is opened as immutable (nothing writes to it).
    sqlite3_close(db_);
    db_ = nullptr;
    const int ro =
        sqlite3_open_v2(immutableUri(path).c_str(), &db_,
                        SQLITE_OPEN_READONLY | SQLITE_OPEN_URI | SQLITE_OPEN_FULLMUTEX, nullptr);
    if (ro == SQLITE_OK &&
        sqlite3_exec(db_, "SELECT count(*) FROM jobs", nullptr, nullptr, nullptr) == SQLITE_OK) {
      rc = SQLITE_OK;
      read_only_ = true;
    }
  }
  if (rc != SQLITE_OK) {
    const StoreError error = sqliteError(db_, rc, "cannot open database " + path);
    sqlite3_close(db_);
    throw error;
  }
  try {
    exec("PRAGMA synchronous = FULL");
    exec("PRAGMA foreign_keys = ON");
    if (!read_only_) exec(kJobSchema);
  } catch (...) {
    sqlite3_close(db_);
    throw;
  }
}

SqliteJobStore::~SqliteJobStore() { sqlite3_close(db_); }

void SqliteJobStore::exec(const char* sql) {
  const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) throw sqliteError(db_, rc, path_);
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
