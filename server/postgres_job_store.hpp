// The job store on a PostgreSQL server (libpq): for deployments that keep their jobs on a
// server-grade database rather than in a local file. The same tables and transactions as the
// embedded SQLite store (server/sqlite_job_store.hpp); the schema is created and migrated on
// start under an advisory lock, in a versioned `schema_migrations` table, so that servers
// starting together migrate it once. Connections come from a small pool, and each statement is
// prepared once per connection.
//
// One gaitoptd per database for now: the queue lives in the server's memory and a start
// re-queues every job left running, so a second server would take the first one's jobs. The
// store holds a session advisory lock for its life, and a second store on the same database
// is refused with a StoreError saying so.
#pragma once

#include <memory>
#include <string>

#include "server/job_store.hpp"

namespace gaitopt::server {

class PgConnection;
class PgPool;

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
  bool markRunning(const std::string& id, double at) override;
  void saveProgress(const std::string& id, const JobProgress& progress) override;
  void finish(const std::string& id, const JobFinish& finish, double at) override;
  bool cancelQueued(const std::string& id, double at) override;
  void requestCancel(const std::string& id) override;
  void requeue(const std::string& id, double at, const std::string& reason) override;
  std::vector<std::string> recover(double at) override;
  std::optional<std::string> result(const std::string& id) override;
  std::optional<std::string> figure(const std::string& id, const std::string& name) override;
  std::vector<std::string> figureNames(const std::string& id) override;

 private:
  bool transition(PgConnection& db, const std::string& id, JobStatus from, JobStatus to, double at,
                  const std::string& reason);

  std::unique_ptr<PgConnection> owner_;  // holds the one-server advisory lock
  std::unique_ptr<PgPool> pool_;
};

// True when `db` names a PostgreSQL database (a postgresql:// or postgres:// URI, or a libpq
// keyword string such as "host=/run/pg dbname=gaitopt"), false for a file path (SQLite).
bool isPostgresConninfo(const std::string& db);

}  // namespace gaitopt::server
