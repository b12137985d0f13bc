// Where gaitoptd keeps its jobs: a small interface, so that the embedded SQLite store
// (server/sqlite_job_store) can be replaced by a server-grade database for deployments with
// several servers. Every method is one atomic transaction and is safe to call from any thread.
// A method returns only after its change is durable.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "server/job_record.hpp"

namespace gaitopt::server {

// A store operation that failed, rolled back whole. `unavailable`: the database cannot be
// read or written now (disk full, read-only, I/O error, locked, unreachable) and the same
// operation may succeed later: the HTTP API answers 503, the solver threads retry. Otherwise
// it is a bug in gaitoptd (a 500).
class StoreError : public std::runtime_error {
 public:
  explicit StoreError(const std::string& what, bool unavailable = false)
      : std::runtime_error(what), unavailable_(unavailable) {}
  bool unavailable() const { return unavailable_; }

 private:
  bool unavailable_;
};

struct JobPage {
  std::vector<JobRecord> jobs;       // newest first
  std::optional<std::int64_t> next;  // the cursor of the next page (a seq), if there is one
};

class JobStore {
 public:
  virtual ~JobStore() = default;

  // Inserts a queued job (id, spec, idempotency_key, created_at of `job`; seq is assigned).
  // When the key is not empty and a job already has it, nothing is inserted and that job is
  // returned instead; `inserted` says which.
  virtual JobRecord insert(const JobRecord& job, bool& inserted) = 0;
  virtual std::optional<JobRecord> find(const std::string& id) = 0;
  virtual std::optional<JobRecord> findByIdempotencyKey(const std::string& key) = 0;
  // Newest first, seq < before (all when empty), only `status` when given, at most `limit`.
  virtual JobPage list(std::optional<JobStatus> status, std::optional<std::int64_t> before,
                       int limit) = 0;
  virtual std::vector<StatusChange> history(const std::string& id) = 0;

  // queued -> running (attempts + 1, started_at = at); false when the job is not queued.
  virtual bool markRunning(const std::string& id, double at) = 0;
  virtual void saveProgress(const std::string& id, const JobProgress& progress) = 0;
  // running -> the run's end, with its documents, in one transaction.
  virtual void finish(const std::string& id, const JobFinish& finish, double at) = 0;
  // queued -> cancelled; false when the job is not queued.
  virtual bool cancelQueued(const std::string& id, double at) = 0;
  // Marks a running job's cancel request (the solver thread finishes it as cancelled).
  virtual void requestCancel(const std::string& id) = 0;
  // running -> queued (a run interrupted by a shutdown), with the reason in the history.
  virtual void requeue(const std::string& id, double at, const std::string& reason) = 0;
  // After a start: every running job (the server died while it ran) back to queued, or to
  // cancelled when a cancel was pending; returns the
  // ids of all queued jobs, oldest first, to be run.
  virtual std::vector<std::string> recover(double at) = 0;

  virtual std::optional<std::string> result(const std::string& id) = 0;
  virtual std::optional<std::string> figure(const std::string& id, const std::string& name) = 0;
  virtual std::vector<std::string> figureNames(const std::string& id) = 0;

  // True when the store can only be read (a read-only file or medium): its jobs and results
  // are served, nothing runs, and every write is a StoreError marked unavailable.
  virtual bool readOnly() const { return false; }
};

}  // namespace gaitopt::server
