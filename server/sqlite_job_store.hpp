// The embedded job store: one SQLite database file in WAL mode with synchronous=FULL, so a
// job is durable once insert() returns (gaitoptd answers 202 only then) and survives kill -9.
// One connection behind a mutex: the store's writes are a few per solver iteration, far below
// what serialising them costs.
#pragma once

#include <mutex>
#include <stdexcept>
#include <string>

#include "server/job_store.hpp"

struct sqlite3;

namespace gaitopt::server {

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
  bool readOnly() const override { return read_only_; }

 private:
  void exec(const char* sql);
  std::optional<JobRecord> findLocked(const char* column, const std::string& value);
  bool transition(const std::string& id, JobStatus from, JobStatus to, double at,
                  const std::string& reason);

  std::string path_;
  sqlite3* db_ = nullptr;
  bool read_only_ = false;
  std::mutex mutex_;
};

}  // namespace gaitopt::server
