#include "server/solver_pool.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace gaitopt::server {
namespace {

constexpr int kSolverNice = 10;  // added to the process's nice value for solver threads
constexpr auto kFirstRetry = std::chrono::milliseconds(100);
constexpr auto kLongestRetry = std::chrono::milliseconds(2000);
// A free solver thread looks for queued jobs this often [s] when nothing announced one (a
// notification lost while the database was away; a store no other server announces to).
constexpr double kClaimPoll = 1.0;
// The lease thread's period [s]: a cancel asked on another server reaches the run within it
// even when its notification is lost.
constexpr double kLeaseTick = 0.5;

}  // namespace

SolverPool::SolverPool(JobStore& store, ServerMetrics& metrics, JobExecutor executor, int workers,
                       LeaseSettings lease, JobObserver* observer)
    : store_(store),
      metrics_(metrics),
      executor_(std::move(executor)),
      workers_(workers),
      lease_(std::move(lease)),
      observer_(observer) {}

SolverPool::~SolverPool() {
  if (!threads_.empty()) shutdown(false, 0.0);
}

void SolverPool::start(const std::string& server_id) {
  lease_.server_id = server_id;
  if (store_.readOnly()) return;  // nothing runs on a store that cannot be written
  const std::vector<std::string> ended =
      store_.recover(lease_.server_id, unixNow(), lease_.max_attempts);
  if (!ended.empty())
    std::fprintf(stderr, "gaitoptd: %zu job(s) this server left running were ended or re-queued\n",
                 ended.size());
  for (int i = 0; i < workers_; ++i) threads_.emplace_back([this] { work(); });
  lease_thread_ = std::thread([this] { keepLeases(); });
}

void SolverPool::jobQueued() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++queued_signals_;
  }
  work_queued_.notify_one();
}

void SolverPool::waitForWork(double seconds) {
  std::unique_lock<std::mutex> lock(mutex_);
  const std::uint64_t seen = queued_signals_;
  work_queued_.wait_for(lock, std::chrono::duration<double>(seconds),
                        [&] { return stopping_ || queued_signals_ != seen; });
}

void SolverPool::work() {
  // Solver threads yield to the HTTP threads: a status request is served at once even when
  // every core is solving (Linux: nice is per thread).
  const int tid = static_cast<int>(::syscall(SYS_gettid));
  ::setpriority(PRIO_PROCESS, tid, std::min(19, ::getpriority(PRIO_PROCESS, tid) + kSolverNice));
  bool told = false;  // that the store is unavailable
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_) return;
    }
    std::optional<JobRecord> job;
    try {
      const double now = unixNow();
      job = store_.claim(lease_.server_id, now, now + lease_.lease_seconds);
      told = false;
    } catch (const StoreError& e) {
      if (!told) std::fprintf(stderr, "gaitoptd: cannot claim a job: %s\n", e.what());
      told = true;
      waitForWork(kClaimPoll);
      continue;
    }
    if (!job) {
      waitForWork(kClaimPoll);
      continue;
    }
    try {
      runOne(*job);
    } catch (const std::exception& e) {
      // A store failure: the job stays as the store has it (running, so that its lease ends
      // and it runs again); the thread goes on with the next.
      std::fprintf(stderr, "gaitoptd: job %s: %s\n", job->id.c_str(), e.what());
    }
  }
}

void SolverPool::keepLeases() {
  bool told = false;  // that the store is unavailable
  while (!leases_ended_) {
    const StoreEvents events = store_.awaitEvents(std::min(kLeaseTick, lease_.lease_seconds / 4));
    if (events.submitted) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++queued_signals_;
      work_queued_.notify_all();
    }
    for (const std::string& id : events.cancelled) cancelHere(id);
    std::vector<std::pair<std::string, std::shared_ptr<RunningJob>>> runs;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      runs.assign(running_.begin(), running_.end());
    }
    try {
      // Renewed before any lease is ended, so that a server back from a pause keeps its runs.
      const double now = unixNow();
      for (const auto& [id, run] : runs) {
        const std::optional<bool> cancel =
            store_.renewLease(id, run->attempt, now + lease_.lease_seconds);
        std::lock_guard<std::mutex> lock(mutex_);
        if (run->ending) continue;  // ended by its own run as it was renewed
        if (!cancel) {
          // Another server runs it now (this one was away longer than the lease): this run
          // stops, and its end writes nothing.
          if (!run->lost)
            std::fprintf(stderr, "gaitoptd: job %s: its lease was taken over; stopping\n",
                         id.c_str());
          run->lost = true;
          run->cancel = true;
        } else if (*cancel && !run->by_user) {
          run->by_user = true;
          run->cancel = true;
        }
      }
      const std::vector<std::string> expired = store_.expireLeases(now, lease_.max_attempts);
      for (const std::string& id : expired)
        std::fprintf(stderr, "gaitoptd: job %s: its lease expired; its run ended\n", id.c_str());
      if (!expired.empty()) jobQueued();
      told = false;
    } catch (const StoreError& e) {
      if (!told) std::fprintf(stderr, "gaitoptd: cannot renew the leases: %s\n", e.what());
      told = true;
    }
  }
}

bool SolverPool::untilStored(const std::string& id, const char* what,
                             const std::function<void()>& write) {
  auto delay = kFirstRetry;
  for (bool waited = false;;) {
    try {
      write();
      if (waited) std::fprintf(stderr, "gaitoptd: job %s: %s stored\n", id.c_str(), what);
      return true;
    } catch (const StoreError& e) {
      if (!e.unavailable()) throw;
      if (!waited)
        std::fprintf(stderr, "gaitoptd: job %s: cannot store its %s (%s); retrying\n", id.c_str(),
                     what, e.what());
      waited = true;
    }
    for (auto slept = std::chrono::milliseconds(0); slept < delay;
         slept += std::chrono::milliseconds(50)) {
      if (abandoned_) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    delay = std::min(delay * 2, kLongestRetry);
  }
}

void SolverPool::runOne(const JobRecord& job) {
  const std::string& id = job.id;
  // Registered until the run ends, so that the lease thread renews it and a cancel finds it.
  auto run = std::make_shared<RunningJob>(job.attempts);
  run->by_user = job.cancel_requested;  // asked while it was being claimed
  run->cancel = job.cancel_requested;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    running_[id] = run;
    if (stopping_) run->cancel = true;  // claimed as the shutdown began: back to queued
  }
  struct Unregister {
    SolverPool& pool;
    const std::string& id;
    ~Unregister() {
      std::lock_guard<std::mutex> lock(pool.mutex_);
      pool.running_.erase(id);
    }
  } unregister{*this, id};

  const double started = job.started_at;
  if (observer_) observer_->statusChanged(id, JobStatus::kRunning, started, "");
  std::fprintf(stderr, "gaitoptd: job %s running (attempt %d)\n", id.c_str(), job.attempts);

  // Progress is advisory: while the store is unavailable it is dropped, not waited for.
  bool progress_lost = false;
  const ProgressSink progress = [&](const JobProgress& p) {
    try {
      store_.saveProgress(id, run->attempt, p);
    } catch (const StoreError& e) {
      if (!e.unavailable()) throw;
      if (!progress_lost)
        std::fprintf(stderr, "gaitoptd: job %s: progress not stored (%s)\n", id.c_str(), e.what());
      progress_lost = true;
    }
  };
  JobFinish finish;
  try {
    finish = executor_(job, run->cancel, progress);
  } catch (const std::exception& e) {
    finish = JobFinish{};
    finish.status = JobStatus::kFailed;
    finish.error_code = "internal_error";
    finish.error_message = e.what();
  }
  bool by_user = false, lost = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    by_user = run->by_user;
    lost = run->lost;
    run->ending = true;
  }
  if (lost) return;  // the run that took it over writes its end
  const double ended = unixNow();
  if (run->cancel && !by_user) {
    const std::string reason = "re-queued: the server shut down while it ran";
    // Not stored: it is still running in the store, and its lease ends it.
    bool requeued = false;
    if (!untilStored(id, "re-queue",
                     [&] { requeued = store_.requeue(id, run->attempt, ended, reason); }))
      return;
    if (!requeued) return;
    if (observer_) observer_->statusChanged(id, JobStatus::kQueued, ended, reason);
    std::fprintf(stderr, "gaitoptd: job %s interrupted by the shutdown, re-queued\n", id.c_str());
    return;
  }
  if (by_user && finish.status != JobStatus::kCancelled) {
    // The cancel came as the solve ended: the user asked for it, so it is honoured.
    finish.status = JobStatus::kCancelled;
    finish.error_code = "cancelled";
    finish.error_message = "cancelled by DELETE while running";
    finish.documents.reset();
  }
  // The store decides whether this run's end counts: only the run that owns the job writes
  // it, so a result is stored and published once even when a lease was taken over.
  bool owned = false;
  if (!untilStored(id, "result", [&] { owned = store_.finish(id, run->attempt, finish, ended); }))
    return;
  if (!owned) {
    std::fprintf(stderr, "gaitoptd: job %s: another run owns it now; this run's end is dropped\n",
                 id.c_str());
    return;
  }
  metrics_.countFinished(finish.status, ended - started);
  if (observer_) {
    if (finish.status == JobStatus::kSucceeded && finish.documents)
      observer_->succeeded(id, finish.documents->result_json);
    observer_->statusChanged(
        id, finish.status, ended,
        finish.error_code.empty() ? "" : finish.error_code + ": " + finish.error_message);
  }
  std::fprintf(stderr, "gaitoptd: job %s %s after %.1f s%s%s\n", id.c_str(),
               toString(finish.status), ended - started, finish.error_code.empty() ? "" : ": ",
               finish.error_message.c_str());
}

bool SolverPool::cancelHere(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = running_.find(id);
  if (it == running_.end()) return false;
  it->second->by_user = true;
  it->second->cancel = true;
  return true;
}

SolverPool::CancelResult SolverPool::cancel(const std::string& id) {
  if (cancelHere(id)) {
    store_.requestCancel(id);  // kept if the server dies before the run ends
    return CancelResult::kStopping;
  }
  const double now = unixNow();
  if (store_.cancelQueued(id, now)) {
    if (observer_)
      observer_->statusChanged(id, JobStatus::kCancelled, now, "cancelled while queued");
    return CancelResult::kCancelled;
  }
  const std::optional<JobRecord> job = store_.find(id);
  if (!job) return CancelResult::kNotFound;
  if (isFinished(job->status)) return CancelResult::kFinished;
  // Running on another server (or claimed a moment ago): its server stops it when it hears
  // of the request, by notification or at its next lease renewal.
  store_.requestCancel(id);
  return CancelResult::kStopping;
}

int SolverPool::running() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(running_.size());
}

void SolverPool::shutdown(bool finish_running, double grace_seconds) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  work_queued_.notify_all();
  if (finish_running) {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_seconds);
    while (running() > 0 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [id, run] : running_) run->cancel = true;
  }
  abandoned_ = true;
  for (std::thread& t : threads_) t.join();
  threads_.clear();
  // The leases are kept until the last run has ended: a run still finishing stays this one's.
  leases_ended_ = true;
  store_.wake();
  if (lease_thread_.joinable()) lease_thread_.join();
}

}  // namespace gaitopt::server
