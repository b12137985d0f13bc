// The embedded job store: one SQLite database file in WAL mode with synchronous=FULL, so a
// job is durable once insert() returns (gaitoptd answers 202 only then) and survives kill -9.
// One writing connection behind a mutex: the store's writes are a few per solver iteration,
// far below what serialising them costs. Reads go through a few read-only connections of
// their own, which WAL lets read while a write waits for its fsync: a status request never
// queues behind a solver's progress write.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "server/job_store.hpp"

namespace gaitopt::server {

class Connection;

class SqliteJobStore final : public JobStore {
 public:
  // Opens (creating if missing) the database at `path`; throws StoreError naming the path.
  // A database the process may not write (a read-only file or medium) is opened read-only.
  explicit SqliteJobStore(const std::string& path);
  ~SqliteJobStore() override;
  SqliteJobStore(const SqliteJobStore&) = delete;
  SqliteJobStore& operator=(const SqliteJobStore&) = delete;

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
  // One server per file: every job left running is from a run that died.
  std::vector<std::string> recover(const std::string& owner, double at, int max_attempts) override;
  std::int64_t queuedCount() override;
  std::optional<std::string> result(const std::string& id) override;
  std::optional<std::string> figure(const std::string& id, const std::string& name) override;
  std::vector<std::string> figureNames(const std::string& id) override;
  bool readOnly() const override { return read_only_; }

 private:
  struct Reader;
  // A read-only connection for this thread's read, held until the lock goes out of scope.
  std::pair<std::unique_lock<std::mutex>, Connection*> reader();
  // The job's status `from` -> `to` with its history, only if it is `from` (and, when
  // attempt > 0, in that attempt); false when not. On the writer, under mutex_.
  bool transition(const std::string& id, JobStatus from, JobStatus to, double at,
                  const std::string& reason, int attempt = 0);
  // Ends the runs of the running jobs whose lease ends before `before`, as expireLeases() says.
  std::vector<std::string> endRuns(double before, double at, int max_attempts,
                                   const std::string& reason);

  std::string path_;
  // The SELECTs of whole jobs rows, built once: their column list depends on the file's schema
  // version (server/job_row.hpp).
  std::string find_by_id_sql_, find_by_key_sql_, list_sql_, list_by_status_sql_;
  std::unique_ptr<Connection> writer_;
  std::mutex mutex_;  // the writer's
  std::vector<std::unique_ptr<Reader>> readers_;
  std::atomic<unsigned> next_reader_{0};
  bool read_only_ = false;
};

}  // namespace gaitopt::server
