// The job store on a PostgreSQL server (libpq): for deployments that keep their jobs on a
// server-grade database rather than in a local file. The same tables and transactions as the
// embedded SQLite store (server/sqlite_job_store.hpp); the schema is created and migrated on
// start under an advisory lock, in a versioned `schema_migrations` table, so that servers
// starting together migrate it once. Connections come from a small pool, and each statement is
// prepared once per connection.
//
// Several gaitoptd share one database: the queue is the jobs table. A server claims the oldest
// queued job with SELECT ... FOR UPDATE SKIP LOCKED (servers claiming at once take different
// jobs) and holds it by a lease it renews; a job whose lease ended is taken back by any server.
// Submissions and cancels are announced with NOTIFY on one channel, which a connection of its
// own LISTENs to (awaitEvents).
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include "server/job_store.hpp"

namespace gaitopt::server {

class PgConnection;
class PgPool;
struct PgParam;

class PostgresJobStore final : public JobStore {
 public:
  // Connects with `conninfo` (a libpq connection string or URI), migrates the schema and opens
  // `pool_size` connections; throws StoreError (unavailable when the server cannot be reached).
  PostgresJobStore(const std::string& conninfo, int pool_size);
  ~PostgresJobStore() override;
  PostgresJobStore(const PostgresJobStore&) = delete;
  PostgresJobStore& operator=(const PostgresJobStore&) = delete;

  JobRecord insert(const JobRecord& job, bool& inserted) override;
  std::optional<JobRecord> find(const std::string& id) override;
  std::optional<JobRecord> findByIdempotencyKey(const std::string& key) override;
  JobPage list(std::optional<JobStatus> status, std::optional<std::int64_t> before,
               int limit) override;
  std::vector<StatusChange> history(const std::string& id) override;
  std::optional<JobRecord> claim(const std::string& owner, double at, double lease_until) override;
  std::optional<bool> renewLease(const std::string& id, int attempt, double until) override;
  void saveProgress(const std::string& id, int attempt, const JobProgress& progress) override;
  bool finish(const std::string& id, int attempt, const JobFinish& finish, double at) override;
  bool cancelQueued(const std::string& id, double at) override;
  void requestCancel(const std::string& id) override;
  bool requeue(const std::string& id, int attempt, double at, const std::string& reason) override;
  std::vector<std::string> expireLeases(double at, int max_attempts) override;
  // The runs whose lease `owner` holds: those of this server's previous life, when it has the
  // same id (a fixed --server-id, or the same host and port).
  std::vector<std::string> recover(const std::string& owner, double at, int max_attempts) override;
  std::int64_t queuedCount() override;
  StoreEvents awaitEvents(double timeout) override;
  void wake() override;
  std::optional<std::string> result(const std::string& id) override;
  std::optional<std::string> figure(const std::string& id, const std::string& name) override;
  std::vector<std::string> figureNames(const std::string& id) override;

 private:
  // The job's status `from` -> `to` with its history, only if it is `from` (and, when
  // attempt > 0, in that attempt); false when not.
  static bool transition(PgConnection& db, const std::string& id, JobStatus from, JobStatus to,
                         double at, const std::string& reason, int attempt = 0);
  // Ends the runs of the running jobs `select` (a SELECT of id, cancel_requested, attempts
  // with the one parameter $1 = `value`) finds, as expireLeases() says.
  std::vector<std::string> endRuns(const char* select, const PgParam& value, double at,
                                   int max_attempts, const std::string& reason);
  // A NOTIFY on the store's channel, sent when db's transaction commits.
  static void notify(PgConnection& db, const std::string& payload);

  int wake_fd_;                             // an eventfd: wake() ends an awaitEvents()
  std::mutex listener_mutex_;               // awaitEvents() runs on one thread at a time
  std::unique_ptr<PgConnection> listener_;  // LISTENs on the store's channel
  std::unique_ptr<PgPool> pool_;
};

// True when `db` names a PostgreSQL database (a postgresql:// or postgres:// URI, or a libpq
// keyword string such as "host=/run/pg dbname=gaitopt"), false for a file path (SQLite).
bool isPostgresConninfo(const std::string& db);

}  // namespace gaitopt::server
