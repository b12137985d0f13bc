// The rendered detail documents of the jobs read lately (GET /v1/jobs/{id}), each kept with the
// job's version (JobRecord::version): reading a job that has not changed costs one row read of
// the store, not its history and figure queries, the spec's parse and the rendering. Only a
// running job's elapsed time is filled in per read. Safe to call from any thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <unordered_map>

#include "server/job_record.hpp"
#include "server/job_store.hpp"

namespace gaitopt::server {

class JobDocumentCache {
 public:
  explicit JobDocumentCache(std::size_t capacity = 1024) : capacity_(capacity) {}

  // renderJson(jobDetailJson(store, job, now)), from the cache when it holds job.version.
  std::string detail(JobStore& store, const JobRecord& job, double now);

 private:
  struct Document {
    std::int64_t version = 0;
    std::mutex mutex;     // guards json: a running job's elapsed time is set per read
    nlohmann::json json;  // a running job's document
    std::string text;     // any other job's, rendered once
  };
  std::mutex mutex_;
  std::unordered_map<std::string, std::shared_ptr<Document>> documents_;
  std::deque<std::string> order_;  // the ids in the order they came in, the oldest evicted first
  std::size_t capacity_;
};

}  // namespace gaitopt::server
