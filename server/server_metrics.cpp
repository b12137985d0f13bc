#include "server/server_metrics.hpp"

#include <cstdarg>
#include <cstdio>

namespace gaitopt::server {
namespace {

// printf into `out`; the attribute has the compiler check every format against its arguments.
[[gnu::format(printf, 2, 3)]] void appendf(std::string& out, const char* fmt, ...) {
  char line[256];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(line, sizeof(line), fmt, args);
  va_end(args);
  out += line;
}

}  // namespace

void ServerMetrics::countRequest(int status_code) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++requests_[status_code];
}

void ServerMetrics::countFinished(JobStatus status, double solve_seconds) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++finished_[toString(status)];
  ++solve_count_;
  solve_sum_ += solve_seconds;
  for (std::size_t i = 0; i < kSolveBuckets.size(); ++i) {
    if (solve_seconds <= kSolveBuckets[i]) {
      ++solve_buckets_[i];
      break;
    }
  }
}

void ServerMetrics::countDdsFailure() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++dds_failures_;
}

std::string ServerMetrics::render(std::optional<std::size_t> queue_depth,
                                  std::size_t queue_capacity, int running, int workers) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string out;
  appendf(out,
          "# HELP gaitopt_queue_depth Jobs queued in the store, for the solver threads of every "
          "server on it.\n");
  if (queue_depth)
    appendf(out, "# TYPE gaitopt_queue_depth gauge\ngaitopt_queue_depth %zu\n", *queue_depth);
  appendf(out, "# HELP gaitopt_queue_capacity Jobs the queue holds before submissions get 503.\n");
  appendf(out, "# TYPE gaitopt_queue_capacity gauge\ngaitopt_queue_capacity %zu\n", queue_capacity);
  appendf(out, "# HELP gaitopt_jobs_running Jobs being solved now.\n");
  appendf(out, "# TYPE gaitopt_jobs_running gauge\ngaitopt_jobs_running %d\n", running);
  appendf(out, "# HELP gaitopt_workers Solver threads.\n");
  appendf(out, "# TYPE gaitopt_workers gauge\ngaitopt_workers %d\n", workers);
  appendf(out, "# HELP gaitopt_jobs_finished_total Jobs finished since start, by final status.\n");
  appendf(out, "# TYPE gaitopt_jobs_finished_total counter\n");
  for (JobStatus s : {JobStatus::kSucceeded, JobStatus::kFailed, JobStatus::kCancelled}) {
    const auto it = finished_.find(toString(s));
    appendf(out, "gaitopt_jobs_finished_total{status=\"%s\"} %llu\n", toString(s),
            static_cast<unsigned long long>(it == finished_.end() ? 0 : it->second));
  }
  appendf(out, "# HELP gaitopt_solve_seconds Wall time of finished solves.\n");
  appendf(out, "# TYPE gaitopt_solve_seconds histogram\n");
  std::uint64_t cumulative = 0;
  for (std::size_t i = 0; i < kSolveBuckets.size(); ++i) {
    cumulative += solve_buckets_[i];
    appendf(out, "gaitopt_solve_seconds_bucket{le=\"%g\"} %llu\n", kSolveBuckets[i],
            static_cast<unsigned long long>(cumulative));
  }
  appendf(out, "gaitopt_solve_seconds_bucket{le=\"+Inf\"} %llu\n",
          static_cast<unsigned long long>(solve_count_));
  appendf(out, "gaitopt_solve_seconds_sum %.6f\n", solve_sum_);
  appendf(out, "gaitopt_solve_seconds_count %llu\n", static_cast<unsigned long long>(solve_count_));
  appendf(out, "# HELP gaitopt_http_requests_total HTTP requests answered, by status code.\n");
  appendf(out, "# TYPE gaitopt_http_requests_total counter\n");
  for (const auto& [code, n] : requests_)
    appendf(out, "gaitopt_http_requests_total{code=\"%d\"} %llu\n", code,
            static_cast<unsigned long long>(n));
  appendf(out,
          "# HELP gaitopt_http_connections_open HTTP connections open now (refused ones aside).\n");
  appendf(out, "# TYPE gaitopt_http_connections_open gauge\ngaitopt_http_connections_open %lld\n",
          static_cast<long long>(connections_open_.load()));
  appendf(
      out,
      "# HELP gaitopt_http_threads HTTP threads now: one per open connection, some kept idle.\n");
  appendf(out, "# TYPE gaitopt_http_threads gauge\ngaitopt_http_threads %d\n",
          http_threads_.load());
  appendf(out,
          "# HELP gaitopt_http_connections_refused_total Connections answered 503 over the cap.\n");
  appendf(out, "# TYPE gaitopt_http_connections_refused_total counter\n");
  appendf(out, "gaitopt_http_connections_refused_total %llu\n",
          static_cast<unsigned long long>(connections_refused_.load()));
  appendf(
      out,
      "# HELP gaitopt_http_request_timeouts_total Requests answered 408: not all there in time.\n");
  appendf(out, "# TYPE gaitopt_http_request_timeouts_total counter\n");
  appendf(out, "gaitopt_http_request_timeouts_total %llu\n",
          static_cast<unsigned long long>(request_timeouts_.load()));
  appendf(out,
          "# HELP gaitopt_dds_publish_failures_total Trajectories and job events not published.\n");
  appendf(out, "# TYPE gaitopt_dds_publish_failures_total counter\n");
  appendf(out, "gaitopt_dds_publish_failures_total %llu\n",
          static_cast<unsigned long long>(dds_failures_));
  return out;
}

}  // namespace gaitopt::server
