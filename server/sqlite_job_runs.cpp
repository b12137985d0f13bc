// The runs of the SQLite store's jobs: a claim of the oldest queued job, its lease and the
// run's end, each one immediate transaction, so a run's writes and a cancel never interleave.
#include <sqlite3.h>

#include <limits>
#include <tuple>

#include "server/sqlite_job_rows.hpp"
#include "server/sqlite_job_store.hpp"
#include "server/sqlite_statement.hpp"

namespace gaitopt::server {

bool SqliteJobStore::transition(const std::string& id, JobStatus from, JobStatus to, double at,
                                const std::string& reason, int attempt) {
  Statement s(*writer_,
              "UPDATE jobs SET status = ?, version = version + 1 "
              "WHERE id = ? AND status = ? AND (? = 0 OR attempts = ?)");
  s.bind(toString(to)).bind(id).bind(toString(from)).bind(attempt).bind(attempt).step();
  if (sqlite3_changes(writer_->handle()) == 0) return false;
  addHistory(*writer_, id, to, at, reason);
  return true;
}

std::optional<JobRecord> SqliteJobStore::claim(const std::string& owner, double at,
                                               double lease_until) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(*writer_);
  std::string id;
  {
    Statement s(*writer_, "SELECT id FROM jobs WHERE status = 'queued' ORDER BY seq LIMIT 1");
    if (!s.step()) return std::nullopt;
    id = s.text(0);
  }
  transition(id, JobStatus::kQueued, JobStatus::kRunning, at, "");
  {
    Statement s(
        *writer_,
        "UPDATE jobs SET attempts = attempts + 1, started_at = ?, progress_iteration = NULL, "
        "lease_owner = ?, lease_until = ? WHERE id = ?");
    s.bind(at).bind(owner).bind(lease_until).bind(id).step();
  }
  std::optional<JobRecord> job = findBy(*writer_, find_by_id_sql_, id);
  tx.commit();
  return job;
}

std::optional<bool> SqliteJobStore::renewLease(const std::string& id, int attempt, double until) {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement s(
      *writer_,
      "UPDATE jobs SET lease_until = ? WHERE id = ? AND status = 'running' AND attempts = ? "
      "RETURNING cancel_requested");
  s.bind(until).bind(id).bind(attempt);
  if (!s.step()) return std::nullopt;
  const bool cancel = s.integer(0) != 0;
  while (s.step()) {
  }
  return cancel;
}

void SqliteJobStore::saveProgress(const std::string& id, int attempt, const JobProgress& p) {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement s(*writer_,
              "UPDATE jobs SET progress_iteration = ?, progress_energy_J = ?, "
              "progress_objective = ?, progress_gradient_norm = ?, progress_residual = ?, "
              "progress_elapsed_seconds = ?, version = version + 1 "
              "WHERE id = ? AND status = 'running' AND attempts = ?");
  s.bind(p.iteration)
      .bind(p.energy_J)
      .bind(p.objective)
      .bind(p.gradient_norm)
      .bind(p.residual)
      .bind(p.elapsed_seconds)
      .bind(id)
      .bind(attempt)
      .step();
}

bool SqliteJobStore::finish(const std::string& id, int attempt, const JobFinish& f, double at) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(*writer_);
  const std::string reason = f.error_code.empty() ? "" : f.error_code + ": " + f.error_message;
  if (!transition(id, JobStatus::kRunning, f.status, at, reason, attempt)) return false;
  {
    Statement s(*writer_,
                "UPDATE jobs SET finished_at = ?, error_code = ?, error_message = ?, "
                "termination = ? WHERE id = ?");
    s.bind(at).bind(f.error_code).bind(f.error_message).bind(f.termination).bind(id).step();
  }
  if (f.documents) {
    Statement r(*writer_, "INSERT OR REPLACE INTO results (job_id, result_json) VALUES (?, ?)");
    r.bind(id).bind(f.documents->result_json).step();
    for (const auto& [name, svg] : f.documents->figures) {
      Statement s(*writer_, "INSERT OR REPLACE INTO figures (job_id, name, svg) VALUES (?, ?, ?)");
      s.bind(id).bind(name).bind(svg).step();
    }
  }
  tx.commit();
  return true;
}

bool SqliteJobStore::requeue(const std::string& id, int attempt, double at,
                             const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(*writer_);
  if (!transition(id, JobStatus::kRunning, JobStatus::kQueued, at, reason, attempt)) return false;
  tx.commit();
  return true;
}

std::vector<std::string> SqliteJobStore::endRuns(double before, double at, int max_attempts,
                                                 const std::string& reason) {
  std::vector<std::tuple<std::string, bool, int>> ended;  // id, cancel requested, attempts
  {
    Statement s(*writer_,
                "SELECT id, cancel_requested, attempts FROM jobs "
                "WHERE status = 'running' AND lease_until < ? ORDER BY seq");
    s.bind(before);
    while (s.step()) ended.emplace_back(s.text(0), s.integer(1) != 0, s.integer(2));
  }
  std::vector<std::string> ids;
  for (const auto& [id, cancel, attempts] : ended) {
    ids.push_back(id);
    const RunEnd end = interruptedRunEnd(cancel, attempts, max_attempts, reason);
    transition(id, JobStatus::kRunning, end.status, at, end.reason);
    if (end.status == JobStatus::kQueued) continue;
    Statement s(*writer_,
                "UPDATE jobs SET finished_at = ?, error_code = ?, error_message = ? WHERE id = ?");
    s.bind(at).bind(end.error_code).bind(end.error_message).bind(id).step();
  }
  return ids;
}

std::vector<std::string> SqliteJobStore::expireLeases(double at, int max_attempts) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(*writer_);
  std::vector<std::string> ids = endRuns(at, at, max_attempts, kLeaseExpiredReason);
  tx.commit();
  return ids;
}

std::vector<std::string> SqliteJobStore::recover(const std::string&, double at, int max_attempts) {
  std::lock_guard<std::mutex> lock(mutex_);
  Transaction tx(*writer_);
  std::vector<std::string> ids =
      endRuns(std::numeric_limits<double>::infinity(), at, max_attempts, kServerStoppedReason);
  tx.commit();
  return ids;
}

}  // namespace gaitopt::server
