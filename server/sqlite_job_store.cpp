// The store's queries: each JobStore method one transaction. The runs of jobs (claims, leases,
// their ends) are in sqlite_job_runs, the tables and the row mapping in sqlite_job_rows, the
// statement and transaction wrappers in sqlite_statement.
#include "server/sqlite_job_store.hpp"

#include <sqlite3.h>

#include <cstdio>
#include <utility>

#include "server/sqlite_job_rows.hpp"
#include "server/sqlite_statement.hpp"

namespace gaitopt::server {
namespace {

// Read connections: more than the machine's two cores gain nothing, fewer would let one slow
// read (a long result document) hold up the status requests behind it.
constexpr int kReaderConnections = 4;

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

// Opens `name` with `flags`; the handle, also on failure (sqlite3_open_v2 makes one to carry
// the error), with its result code in `rc`.
sqlite3* open(const std::string& name, int flags, int& rc) {
  sqlite3* db = nullptr;
  rc = sqlite3_open_v2(name.c_str(), &db, flags, nullptr);
  if (rc == SQLITE_OK) sqlite3_busy_timeout(db, 5000);
  return db;
}

}  // namespace

struct SqliteJobStore::Reader {
  std::mutex mutex;
  Connection connection;
  explicit Reader(sqlite3* db) : connection(db) {}
};

SqliteJobStore::SqliteJobStore(const std::string& path) : path_(path) {
  int rc = SQLITE_OK;
  sqlite3* db = open(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, rc);
  if (rc == SQLITE_OK)
    rc = sqlite3_exec(db, "PRAGMA journal_mode = WAL", nullptr, nullptr, nullptr);
  read_only_ = rc == SQLITE_OK && sqlite3_db_readonly(db, "main") == 1;
  std::string read_name = path;
  int read_flags = SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX;
  if ((rc & 0xff) == SQLITE_CANTOPEN || (rc & 0xff) == SQLITE_READONLY) {
    // A WAL database on a read-only medium cannot be opened for reading either, since its
    // shared-memory file cannot be made: it is opened as immutable (nothing writes to it).
    sqlite3_close(db);
    read_name = immutableUri(path);
    read_flags |= SQLITE_OPEN_URI;
    db = open(read_name, read_flags, rc);
    if (rc == SQLITE_OK &&
        sqlite3_exec(db, "SELECT count(*) FROM jobs", nullptr, nullptr, nullptr) == SQLITE_OK) {
      read_only_ = true;
    } else if (rc == SQLITE_OK) {
      rc = SQLITE_CANTOPEN;
    }
  }
  if (rc != SQLITE_OK) {
    const StoreError error = sqliteError(db, rc, "cannot open database " + path);
    sqlite3_close(db);
    throw error;
  }
  writer_ = std::make_unique<Connection>(db);
  writer_->exec("PRAGMA synchronous = FULL", path_);
  writer_->exec("PRAGMA foreign_keys = ON", path_);
  if (!read_only_) migrateSchema(*writer_, path_);
  const int schema = schemaVersion(*writer_);
  const std::string select = "SELECT " + jobColumns(schema >= 2, schema >= 3) + " FROM jobs";
  find_by_id_sql_ = select + " WHERE id = ?";
  find_by_key_sql_ = select + " WHERE idempotency_key = ?";
  list_sql_ = select + " WHERE seq < ? ORDER BY seq DESC LIMIT ?";
  list_by_status_sql_ = select + " WHERE seq < ? AND status = ? ORDER BY seq DESC LIMIT ?";
  for (int i = 0; i < kReaderConnections; ++i) {
    sqlite3* r = open(read_name, read_flags, rc);
    if (rc != SQLITE_OK) {
      const StoreError error = sqliteError(r, rc, "cannot open database " + path + " to read");
      sqlite3_close(r);
      throw error;
    }
    readers_.push_back(std::make_unique<Reader>(r));
    // A first read opens the connection's WAL and shared-memory files now, so that a broken
    // file shows at the start and the server's descriptors stay the same while it serves.
    readers_.back()->connection.exec("SELECT count(*) FROM jobs", path_);
  }
}

SqliteJobStore::~SqliteJobStore() = default;

std::pair<std::unique_lock<std::mutex>, Connection*> SqliteJobStore::reader() {
  const unsigned start = next_reader_.fetch_add(1, std::memory_order_relaxed);
  for (unsigned i = 0; i < readers_.size(); ++i) {
    Reader& r = *readers_[(start + i) % readers_.size()];
    std::unique_lock<std::mutex> lock(r.mutex, std::try_to_lock);
    if (lock.owns_lock()) return {std::move(lock), &r.connection};
  }
  Reader& r = *readers_[start % readers_.size()];
  return {std::unique_lock<std::mutex>(r.mutex), &r.connection};
}

JobRecord SqliteJobStore::insert(const JobRecord& job, bool& inserted) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(*writer_);
  if (!job.idempotency_key.empty()) {
    if (auto existing = findBy(*writer_, find_by_key_sql_, job.idempotency_key)) {
      inserted = false;
      return *existing;
    }
  }
  {
    Statement s(*writer_,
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
  addHistory(*writer_, job.id, JobStatus::kQueued, job.created_at, "");
  JobRecord stored = *findBy(*writer_, find_by_id_sql_, job.id);
  tx.commit();
  inserted = true;
  return stored;
}

std::optional<JobRecord> SqliteJobStore::find(const std::string& id) {
  auto [lock, db] = reader();
  return findBy(*db, find_by_id_sql_, id);
}

std::optional<JobRecord> SqliteJobStore::findByIdempotencyKey(const std::string& key) {
  auto [lock, db] = reader();
  return findBy(*db, find_by_key_sql_, key);
}

JobPage SqliteJobStore::list(std::optional<JobStatus> status, std::optional<std::int64_t> before,
                             int limit) {
  auto [lock, db] = reader();
  Statement s(*db, status ? list_by_status_sql_.c_str() : list_sql_.c_str());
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
  auto [lock, db] = reader();
  Statement s(*db, "SELECT status, at, reason FROM status_history WHERE job_id = ? ORDER BY rowid");
  s.bind(id);
  std::vector<StatusChange> out;
  while (s.step())
    out.push_back({parseJobStatus(s.text(0)).value_or(JobStatus::kFailed), s.real(1), s.text(2)});
  return out;
}

bool SqliteJobStore::cancelQueued(const std::string& id, double at) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(*writer_);
  if (!transition(id, JobStatus::kQueued, JobStatus::kCancelled, at, "cancelled while queued"))
    return false;
  Statement s(*writer_,
              "UPDATE jobs SET cancel_requested = 1, finished_at = ?, error_code = 'cancelled', "
              "error_message = 'cancelled by DELETE while queued' WHERE id = ?");
  s.bind(at).bind(id).step();
  tx.commit();
  return true;
}

void SqliteJobStore::requestCancel(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement s(*writer_, "UPDATE jobs SET cancel_requested = 1, version = version + 1 WHERE id = ?");
  s.bind(id).step();
}

std::int64_t SqliteJobStore::queuedCount() {
  auto [lock, db] = reader();
  Statement s(*db, "SELECT COUNT(*) FROM jobs WHERE status = 'queued'");
  s.step();
  return s.integer(0);
}

std::optional<std::string> SqliteJobStore::result(const std::string& id) {
  auto [lock, db] = reader();
  Statement s(*db, "SELECT result_json FROM results WHERE job_id = ?");
  s.bind(id);
  if (!s.step()) return std::nullopt;
  return s.text(0);
}

std::optional<std::string> SqliteJobStore::figure(const std::string& id, const std::string& name) {
  auto [lock, db] = reader();
  Statement s(*db, "SELECT svg FROM figures WHERE job_id = ? AND name = ?");
  s.bind(id).bind(name);
  if (!s.step()) return std::nullopt;
  return s.text(0);
}

std::vector<std::string> SqliteJobStore::figureNames(const std::string& id) {
  auto [lock, db] = reader();
  Statement s(*db, "SELECT name FROM figures WHERE job_id = ? ORDER BY rowid");
  s.bind(id);
  std::vector<std::string> out;
  while (s.step()) out.push_back(s.text(0));
  return out;
}

}  // namespace gaitopt::server
