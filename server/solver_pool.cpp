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

}  // namespace

SolverPool::SolverPool(JobStore& store, JobQueue& queue, ServerMetrics& metrics,
                       JobExecutor executor, int workers, JobObserver* observer)
    : store_(store),
      queue_(queue),
      metrics_(metrics),
      executor_(std::move(executor)),
      workers_(workers),
      observer_(observer) {}

SolverPool::~SolverPool() {
  if (!threads_.empty()) shutdown(false, 0.0);
}

void SolverPool::start() {
  for (int i = 0; i < workers_; ++i) threads_.emplace_back([this] { work(); });
}

void SolverPool::work() {
  // Solver threads yield to the HTTP threads: a status request is served at once even when
  // every core is solving (Linux: nice is per thread).
  const int tid = static_cast<int>(::syscall(SYS_gettid));
  ::setpriority(PRIO_PROCESS, tid, std::min(19, ::getpriority(PRIO_PROCESS, tid) + kSolverNice));
  while (const auto id = queue_.pop()) {
    try {
      runOne(*id);
    } catch (const std::exception& e) {
      // A store failure: the job stays as the store has it (queued or running, so it runs
      // again after a restart); the thread goes on with the next.
      std::fprintf(stderr, "gaitoptd: job %s: %s\n", id->c_str(), e.what());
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

void SolverPool::runOne(const std::string& id) {
  // Registered before it is marked running, so a cancel always finds a running job here;
  // unregistered on every way out.
  auto run = std::make_shared<RunningJob>();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return;  // stays queued for the next start
    running_[id] = run;
  }
  struct Unregister {
    SolverPool& pool;
    const std::string& id;
    ~Unregister() {
      std::lock_guard<std::mutex> lock(pool.mutex_);
      pool.running_.erase(id);
    }
  } unregister{*this, id};

  const double started = unixNow();
  bool marked = false;
  std::optional<JobRecord> job;
  if (!untilStored(id, "start", [&] { marked = store_.markRunning(id, started); })) return;
  if (!marked) return;  // cancelled while it waited
  if (!untilStored(id, "start", [&] { job = store_.find(id); }) || !job) return;
  if (observer_) observer_->statusChanged(id, JobStatus::kRunning, started, "");
  std::fprintf(stderr, "gaitoptd: job %s running (attempt %d)\n", id.c_str(), job->attempts);

  // Progress is advisory: while the store is unavailable it is dropped, not waited for.
  bool progress_lost = false;
  const ProgressSink progress = [&](const JobProgress& p) {
    try {
      store_.saveProgress(id, p);
    } catch (const StoreError& e) {
      if (!e.unavailable()) throw;
      if (!progress_lost)
        std::fprintf(stderr, "gaitoptd: job %s: progress not stored (%s)\n", id.c_str(), e.what());
      progress_lost = true;
    }
  };
  JobFinish finish;
  try {
    finish = executor_(*job, run->cancel, progress);
  } catch (const std::exception& e) {
    finish = JobFinish{};
    finish.status = JobStatus::kFailed;
    finish.error_code = "internal_error";
    finish.error_message = e.what();
  }
  bool by_user = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    by_user = run->by_user;
  }
  const double ended = unixNow();
  if (run->cancel && !by_user) {
    const std::string reason = "re-queued: the server shut down while it ran";
    // Not stored: it is still running in the store, and the next start re-queues it.
    if (!untilStored(id, "re-queue", [&] { store_.requeue(id, ended, reason); })) return;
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
  if (!untilStored(id, "result", [&] { store_.finish(id, finish, ended); })) return;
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

SolverPool::CancelResult SolverPool::cancel(const std::string& id) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = running_.find(id);
    if (it != running_.end()) {
      it->second->by_user = true;
      it->second->cancel = true;
      store_.requestCancel(id);
      return CancelResult::kStopping;
    }
  }
  const double now = unixNow();
  if (store_.cancelQueued(id, now)) {
    queue_.remove(id);
    if (observer_)
      observer_->statusChanged(id, JobStatus::kCancelled, now, "cancelled while queued");
    return CancelResult::kCancelled;
  }
  const std::optional<JobRecord> job = store_.find(id);
  if (!job) return CancelResult::kNotFound;
  return isFinished(job->status) ? CancelResult::kFinished : CancelResult::kStopping;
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
  queue_.close();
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
}

}  // namespace gaitopt::server
