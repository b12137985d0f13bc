// The solver threads: each pops a job id from the queue, marks the job running, runs it with
// the executor and records how it ended. Separate from the HTTP threads, so status requests
// stay fast while every solver is busy. A job that throws fails with its reason; it never
// takes the process down. While the store is unavailable (a full disk, a read-only file) the
// threads wait for it and retry, so a finished solve is written once the store is back.
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/job_executor.hpp"
#include "server/job_observer.hpp"
#include "server/job_queue.hpp"
#include "server/job_store.hpp"
#include "server/server_metrics.hpp"

namespace gaitopt::server {

class SolverPool {
 public:
  // `observer` (may be null) hears of every change the pool makes.
  SolverPool(JobStore& store, JobQueue& queue, ServerMetrics& metrics, JobExecutor executor,
             int workers, JobObserver* observer = nullptr);
  ~SolverPool();  // shutdown(false, 0) if still running
  SolverPool(const SolverPool&) = delete;
  SolverPool& operator=(const SolverPool&) = delete;

  void start();

  enum class CancelResult {
    kCancelled,  // it was queued: cancelled now
    kStopping,   // it is running: its solver stops within about a second
    kFinished,   // it had finished already: nothing to cancel
    kNotFound,
  };
  CancelResult cancel(const std::string& id);

  int running() const;
  int workers() const { return workers_; }

  // Stops: no new job starts (the queue is closed; queued jobs stay queued in the store for the
  // next start). finish_running: waits up to grace_seconds for the running jobs to finish, then
  // interrupts the rest; otherwise interrupts them at once. Interrupted jobs go back to queued
  // (a shutdown is not the user's cancel) and run again after a restart. Returns when every
  // solver thread has ended.
  void shutdown(bool finish_running, double grace_seconds);

 private:
  struct RunningJob {
    std::atomic<bool> cancel{false};
    bool by_user = false;  // guarded by mutex_
  };
  void work();
  void runOne(const std::string& id);
  // Runs `write` until the store takes it, waiting while it is unavailable; false when the
  // pool is abandoned first (the job then stays as the store has it, for the next start).
  bool untilStored(const std::string& id, const char* what, const std::function<void()>& write);

  JobStore& store_;
  JobQueue& queue_;
  ServerMetrics& metrics_;
  JobExecutor executor_;
  const int workers_;
  JobObserver* observer_;
  std::vector<std::thread> threads_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<RunningJob>> running_;
  bool stopping_ = false;
  std::atomic<bool> abandoned_{false};  // the shutdown interrupts the running jobs
};

}  // namespace gaitopt::server
