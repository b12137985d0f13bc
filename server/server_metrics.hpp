// gaitoptd's counters, served at /metrics in the Prometheus text format (version 0.0.4).
// Counters count since the process started; the gauges are read when scraped.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "server/job_record.hpp"

namespace gaitopt::server {

class ServerMetrics {
 public:
  // Upper bounds [s] of the solve-time histogram's buckets (+Inf is added).
  static constexpr std::array<double, 10> kSolveBuckets = {1,  2,   5,   10,  30,
                                                           60, 120, 300, 600, 1800};

  void countRequest(int status_code);
  void countFinished(JobStatus status, double solve_seconds);
  void countDdsFailure();
  // The HTTP connection layer (server/http_connections.hpp).
  void connectionOpened() { ++connections_open_; }
  void connectionClosed() { --connections_open_; }
  void countConnectionRefused() { ++connections_refused_; }
  void countRequestTimeout() { ++request_timeouts_; }
  void httpThreadsChanged(int delta) { http_threads_ += delta; }

  // The exposition text; queue depth, running and capacity are the gauges' current values.
  // queue_depth (the store's, shared by every server on it) is left out when the store could
  // not be read.
  std::string render(std::optional<std::size_t> queue_depth, std::size_t queue_capacity,
                     int running, int workers) const;

 private:
  mutable std::mutex mutex_;
  std::map<int, std::uint64_t> requests_;
  std::map<std::string, std::uint64_t> finished_;
  std::array<std::uint64_t, kSolveBuckets.size()> solve_buckets_{};  // non-cumulative
  std::uint64_t solve_count_ = 0;
  double solve_sum_ = 0.0;
  std::uint64_t dds_failures_ = 0;
  std::atomic<std::int64_t> connections_open_{0};
  std::atomic<std::uint64_t> connections_refused_{0};
  std::atomic<std::uint64_t> request_timeouts_{0};
  std::atomic<int> http_threads_{0};
};

}  // namespace gaitopt::server
