// The runs of the PostgreSQL store's jobs: the claim of the oldest queued job that no other
// server is claiming, its lease and the run's end. Every write of a run names its attempt, so
// that a server whose lease was taken over (it was paused, or cut off from the database for
// longer than the lease) changes nothing of the run that replaced its own.
#include "server/job_row.hpp"
#include "server/postgres_connection.hpp"
#include "server/postgres_job_rows.hpp"
#include "server/postgres_job_store.hpp"

namespace gaitopt::server {
namespace {

// The running jobs whose runs end, locked (SKIP LOCKED: two servers ending leases at once end
// each run once, neither waiting): those whose lease ended before $1, and those of server $1.
constexpr const char* kExpiredRuns =
    "SELECT id, cancel_requested, attempts FROM jobs WHERE status = 'running' "
    "AND lease_until < $1 ORDER BY seq FOR UPDATE SKIP LOCKED";
constexpr const char* kServerRuns =
    "SELECT id, cancel_requested, attempts FROM jobs WHERE status = 'running' "
    "AND lease_owner = $1 ORDER BY seq FOR UPDATE SKIP LOCKED";

}  // namespace

bool PostgresJobStore::transition(PgConnection& db, const std::string& id, JobStatus from,
                                  JobStatus to, double at, const std::string& reason, int attempt) {
  PgResult r = db.exec(
      "UPDATE jobs SET status = $1, version = version + 1 "
      "WHERE id = $2 AND status = $3 AND ($4 = 0 OR attempts = $4)",
      {toString(to), id, toString(from), attempt});
  if (r.affected() == 0) return false;
  addHistory(db, id, to, at, reason);
  return true;
}

std::optional<JobRecord> PostgresJobStore::claim(const std::string& owner, double at,
                                                 double lease_until) {
  auto db = pool_->acquire();
  PgTransaction tx(*db);
  // SKIP LOCKED: a row another server is claiming now is passed over, not waited for.
  PgResult r = db->exec(
      "UPDATE jobs SET status = 'running', attempts = attempts + 1, started_at = $1, "
      "progress_iteration = NULL, lease_owner = $2, lease_until = $3, version = version + 1 "
      "WHERE seq = (SELECT seq FROM jobs WHERE status = 'queued' ORDER BY seq LIMIT 1 "
      "FOR UPDATE SKIP LOCKED) RETURNING id",
      {at, owner, lease_until});
  if (r.rows() == 0) return std::nullopt;
  const std::string id = r.text(0);
  addHistory(*db, id, JobStatus::kRunning, at, "");
  std::optional<JobRecord> job = findBy(*db, selects().by_id, id);
  tx.commit();
  return job;
}

std::optional<bool> PostgresJobStore::renewLease(const std::string& id, int attempt, double until) {
  auto db = pool_->acquire();
  PgResult r = db->exec(
      "UPDATE jobs SET lease_until = $1 WHERE id = $2 AND status = 'running' AND attempts = $3 "
      "RETURNING cancel_requested",
      {until, id, attempt});
  if (r.rows() == 0) return std::nullopt;
  return r.integer(0) != 0;
}

void PostgresJobStore::saveProgress(const std::string& id, int attempt, const JobProgress& p) {
  auto db = pool_->acquire();
  db->exec(
      "UPDATE jobs SET progress_iteration = $1, progress_energy_J = $2, progress_objective = $3, "
      "progress_gradient_norm = $4, progress_residual = $5, progress_elapsed_seconds = $6, "
      "version = version + 1 WHERE id = $7 AND status = 'running' AND attempts = $8",
      {p.iteration, p.energy_J, p.objective, p.gradient_norm, p.residual, p.elapsed_seconds, id,
       attempt});
}

bool PostgresJobStore::finish(const std::string& id, int attempt, const JobFinish& f, double at) {
  auto db = pool_->acquire();
  PgTransaction tx(*db);
  const std::string reason = f.error_code.empty() ? "" : f.error_code + ": " + f.error_message;
  if (!transition(*db, id, JobStatus::kRunning, f.status, at, reason, attempt)) return false;
  db->exec(
      "UPDATE jobs SET finished_at = $1, error_code = $2, error_message = $3, termination = $4 "
      "WHERE id = $5",
      {at, f.error_code, f.error_message, f.termination, id});
  if (f.documents) {
    db->exec(
        "INSERT INTO results (job_id, result_json) VALUES ($1, $2) "
        "ON CONFLICT (job_id) DO UPDATE SET result_json = EXCLUDED.result_json",
        {id, f.documents->result_json});
    for (const auto& [name, svg] : f.documents->figures)
      db->exec(
          "INSERT INTO figures (job_id, name, svg) VALUES ($1, $2, $3) "
          "ON CONFLICT (job_id, name) DO UPDATE SET svg = EXCLUDED.svg",
          {id, name, svg});
  }
  tx.commit();
  return true;
}

bool PostgresJobStore::requeue(const std::string& id, int attempt, double at,
                               const std::string& reason) {
  auto db = pool_->acquire();
  PgTransaction tx(*db);
  if (!transition(*db, id, JobStatus::kRunning, JobStatus::kQueued, at, reason, attempt))
    return false;
  notify(*db, "submitted");  // another server may run it now
  tx.commit();
  return true;
}

std::vector<std::string> PostgresJobStore::endRuns(const char* select, const PgParam& value,
                                                   double at, int max_attempts,
                                                   const std::string& reason) {
  auto db = pool_->acquire();
  PgTransaction tx(*db);
  PgResult running = db->exec(select, {value});
  std::vector<std::string> ids;
  bool requeued = false;
  for (int i = 0; i < running.rows(); ++i) {
    running.row(i);
    const std::string id = running.text(0);
    const RunEnd end = interruptedRunEnd(
        running.integer(1) != 0, static_cast<int>(running.integer(2)), max_attempts, reason);
    ids.push_back(id);
    transition(*db, id, JobStatus::kRunning, end.status, at, end.reason);
    if (end.status == JobStatus::kQueued) {
      requeued = true;
      continue;
    }
    db->exec("UPDATE jobs SET finished_at = $1, error_code = $2, error_message = $3 WHERE id = $4",
             {at, end.error_code, end.error_message, id});
  }
  if (requeued) notify(*db, "submitted");
  tx.commit();
  return ids;
}

std::vector<std::string> PostgresJobStore::expireLeases(double at, int max_attempts) {
  return endRuns(kExpiredRuns, at, at, max_attempts, kLeaseExpiredReason);
}

std::vector<std::string> PostgresJobStore::recover(const std::string& owner, double at,
                                                   int max_attempts) {
  return endRuns(kServerRuns, owner, at, max_attempts, kServerStoppedReason);
}

}  // namespace gaitopt::server
