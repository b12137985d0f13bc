// Where gaitoptd keeps its jobs: a small interface, so that the embedded SQLite store
// (server/sqlite_job_store) can be replaced by a server-grade database for deployments with
// several servers. Every method is one atomic transaction and is safe to call from any thread.
// A method returns only after its change is durable.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>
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

// What other servers did: submitted jobs (a claim may find one), cancels they asked for.
struct StoreEvents {
  bool submitted = false;
  std::vector<std::string> cancelled;  // ids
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

  // The run of a job: the oldest queued job moves to running, owned by the server `owner`
  // (attempts + 1, started_at = at, its lease until `lease_until`); nullopt when none is
  // queued. Servers claiming at once get different jobs. Each later write of the run names its
  // attempt: once the job has another run (its lease expired and another server took it) or
  // has ended, the old run's writes change nothing.
  virtual std::optional<JobRecord> claim(const std::string& owner, double at,
                                         double lease_until) = 0;
  // The run's lease extended to `until`: nullopt when the run no longer owns the job, else
  // whether a cancel was requested (by any server).
  virtual std::optional<bool> renewLease(const std::string& id, int attempt, double until) = 0;
  virtual void saveProgress(const std::string& id, int attempt, const JobProgress& progress) = 0;
  // running -> the run's end, with its documents, in one transaction; false (nothing written)
  // when the run no longer owns the job. The one place that decides whose result counts.
  virtual bool finish(const std::string& id, int attempt, const JobFinish& finish, double at) = 0;
  // queued -> cancelled; false when the job is not queued.
  virtual bool cancelQueued(const std::string& id, double at) = 0;
  // Marks a running job's cancel request (its server's run finishes it as cancelled).
  virtual void requestCancel(const std::string& id) = 0;
  // running -> queued (a run interrupted by a shutdown), with the reason in the history.
  virtual bool requeue(const std::string& id, int attempt, double at,
                       const std::string& reason) = 0;
  // Every running job whose lease ended before `at` (its server stopped renewing it) ends its
  // run: back to queued, cancelled when a cancel was pending, failed when it has had
  // max_attempts runs. Returns the ids, oldest first.
  virtual std::vector<std::string> expireLeases(double at, int max_attempts) = 0;
  // After a start of the server `owner`: the runs it left (it died while they ran) end as
  // expireLeases ends them, at once rather than when their leases end.
  virtual std::vector<std::string> recover(const std::string& owner, double at,
                                           int max_attempts) = 0;
  // Jobs queued now (on every server).
  virtual std::int64_t queuedCount() = 0;
  // Waits up to `timeout` [s] for news from other servers sharing the store, and returns it.
  // A store no other server can share has none: it returns after the timeout, or at once
  // when wake() is called.
  virtual StoreEvents awaitEvents(double timeout);
  // Ends an awaitEvents() now (a shutdown).
  virtual void wake();

  virtual std::optional<std::string> result(const std::string& id) = 0;
  virtual std::optional<std::string> figure(const std::string& id, const std::string& name) = 0;
  virtual std::vector<std::string> figureNames(const std::string& id) = 0;

  // True when the store can only be read (a read-only file or medium): its jobs and results
  // are served, nothing runs, and every write is a StoreError marked unavailable.
  virtual bool readOnly() const { return false; }

 private:
  std::mutex events_mutex_;  // the default awaitEvents()'s
  std::condition_variable events_woken_;
  bool woken_ = false;
};

}  // namespace gaitopt::server
