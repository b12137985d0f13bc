// The solver threads: each claims the oldest queued job from the store, runs it with the
// executor and records how it ended. Separate from the HTTP threads, so status requests stay
// fast while every solver is busy. A job that throws fails with its reason; it never takes the
// process down. While the store is unavailable (a full disk, a read-only file, a database
// restarting) the threads wait for it and retry, so a finished solve is written once the store
// is back.
//
// The store is the queue, shared by every server on it: a thread claims a job only when it is
// free, so a server holds at most as many jobs as it has solver threads. A lease thread renews
// the leases of the jobs running here, hears of other servers' submissions and cancels
// (JobStore::awaitEvents) and ends the runs whose leases expired, wherever they ran.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/job_executor.hpp"
#include "server/job_observer.hpp"
#include "server/job_store.hpp"
#include "server/server_metrics.hpp"

namespace gaitopt::server {

// How this server holds the jobs it runs.
struct LeaseSettings {
  std::string server_id;        // the lease's owner: unique among the servers on one store
  double lease_seconds = 10.0;  // a run not renewed for this long may be taken over [s]
  int max_attempts = 3;         // runs of a job that end without their server, before it fails
};

class SolverPool {
 public:
  // `observer` (may be null) hears of every change the pool makes.
  SolverPool(JobStore& store, ServerMetrics& metrics, JobExecutor executor, int workers,
             LeaseSettings lease, JobObserver* observer = nullptr);
  ~SolverPool();  // shutdown(false, 0) if still running
  SolverPool(const SolverPool&) = delete;
  SolverPool& operator=(const SolverPool&) = delete;

  // As the server `server_id` (the lease's owner): ends the runs this server's previous life
  // left (JobStore::recover), then starts the solver threads and the lease thread. Nothing
  // starts on a read-only store.
  void start(const std::string& server_id);
  // A job was queued here: a free solver thread claims it now rather than at its next look.
  void jobQueued();

  enum class CancelResult {
    kCancelled,  // it was queued: cancelled now
    kStopping,   // it is running (here or on another server): it stops within about a second
    kFinished,   // it had finished already: nothing to cancel
    kNotFound,
  };
  CancelResult cancel(const std::string& id);

  int running() const;
  int workers() const { return workers_; }

  // Stops: no new job is claimed (queued jobs stay queued in the store, for any server).
  // finish_running: waits up to grace_seconds for the running jobs to finish, then interrupts
  // the rest; otherwise interrupts them at once. Interrupted jobs go back to queued (a shutdown
  // is not the user's cancel). Returns when every thread has ended.
  void shutdown(bool finish_running, double grace_seconds);

 private:
  struct RunningJob {
    explicit RunningJob(int attempt) : attempt(attempt) {}
    const int attempt;
    std::atomic<bool> cancel{false};
    bool by_user = false;  // guarded by mutex_
    bool lost = false;     // guarded by mutex_: the lease was taken over
    bool ending = false;   // guarded by mutex_: its end is being written (no more renewals)
  };
  void work();
  void keepLeases();
  void runOne(const JobRecord& job);
  // Stops the run of `id` here, if it runs here, as the user's cancel; false if it does not.
  bool cancelHere(const std::string& id);
  // Runs `write` until the store takes it, waiting while it is unavailable; false when the
  // pool is abandoned first (the job then stays as the store has it).
  bool untilStored(const std::string& id, const char* what, const std::function<void()>& write);
  // Sleeps up to `seconds`, or less when a job is queued or the pool stops.
  void waitForWork(double seconds);

  JobStore& store_;
  ServerMetrics& metrics_;
  JobExecutor executor_;
  const int workers_;
  LeaseSettings lease_;  // server_id set by start()
  JobObserver* observer_;
  std::vector<std::thread> threads_;
  std::thread lease_thread_;
  mutable std::mutex mutex_;
  std::condition_variable work_queued_;
  std::uint64_t queued_signals_ = 0;  // guarded by mutex_: counts jobQueued() calls
  std::map<std::string, std::shared_ptr<RunningJob>> running_;
  bool stopping_ = false;
  std::atomic<bool> abandoned_{false};     // the shutdown interrupts the running jobs
  std::atomic<bool> leases_ended_{false};  // every solver thread has ended
};

}  // namespace gaitopt::server
