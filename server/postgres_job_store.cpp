// The PostgreSQL store's queries: each JobStore method one transaction (or one statement).
// The runs of jobs (claims, leases, their ends) are in postgres_job_runs, the schema in
// postgres_job_rows; the row mapping is shared with the SQLite store (server/job_row.hpp).
#include "server/postgres_job_store.hpp"

#include <libpq-fe.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>

#include "server/job_row.hpp"
#include "server/postgres_connection.hpp"
#include "server/postgres_job_rows.hpp"

namespace gaitopt::server {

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
    : wake_fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
  if (wake_fd_ < 0) throw StoreError("store: eventfd: " + std::string(std::strerror(errno)));
  listener_ = std::make_unique<PgConnection>(conninfo);
  migrate(*listener_);
  listener_->command((std::string("LISTEN ") + kJobsChannel).c_str());
  pool_ = std::make_unique<PgPool>(conninfo, pool_size);
}

PostgresJobStore::~PostgresJobStore() { ::close(wake_fd_); }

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
  notify(*db, "submitted");  // delivered at the commit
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
  PgTransaction tx(*db);
  db->exec("UPDATE jobs SET cancel_requested = 1, version = version + 1 WHERE id = $1", {id});
  notify(*db, "cancel " + id);  // its server stops it now, not at its next lease renewal
  tx.commit();
}

std::int64_t PostgresJobStore::queuedCount() {
  auto db = pool_->acquire();
  return db->exec("SELECT COUNT(*) FROM jobs WHERE status = 'queued'").integer(0);
}

void PostgresJobStore::notify(PgConnection& db, const std::string& payload) {
  db.exec("SELECT pg_notify($1, $2)", {kJobsChannel, payload});
}

StoreEvents PostgresJobStore::awaitEvents(double timeout) {
  StoreEvents events;
  std::lock_guard<std::mutex> lock(listener_mutex_);
  try {
    if (!listener_->healthy()) {
      // Notifications sent while it was away are lost: a claim finds what they announced.
      listener_->reconnect();
      listener_->command((std::string("LISTEN ") + kJobsChannel).c_str());
      events.submitted = true;
    }
    for (const PgNotification& n : listener_->awaitNotifications(timeout, wake_fd_)) {
      if (n.payload == "submitted") events.submitted = true;
      if (n.payload.rfind("cancel ", 0) == 0) events.cancelled.push_back(n.payload.substr(7));
    }
  } catch (const StoreError& e) {
    if (!e.unavailable()) throw;
    // The database is away: wait as a timeout would, then try again.
    pollfd p{wake_fd_, POLLIN, 0};
    ::poll(&p, 1, static_cast<int>(timeout * 1000.0));
  }
  std::uint64_t count = 0;
  while (::read(wake_fd_, &count, sizeof(count)) > 0) {
  }
  return events;
}

void PostgresJobStore::wake() {
  const std::uint64_t one = 1;
  if (::write(wake_fd_, &one, sizeof(one)) < 0) {
    // Only a full counter fails (EAGAIN): the wake is pending already.
  }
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
