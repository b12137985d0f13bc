#include "server/job_document_cache.hpp"

#include <utility>

#include "server/http_response.hpp"
#include "server/job_json.hpp"

namespace gaitopt::server {

std::string JobDocumentCache::detail(JobStore& store, const JobRecord& job, double now) {
  const bool running = job.status == JobStatus::kRunning;
  std::shared_ptr<Document> document;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = documents_.find(job.id);
    if (it != documents_.end() && it->second->version == job.version) document = it->second;
  }
  if (!document) {
    // Built from reads after the record's, so it is never older than job.version.
    document = std::make_shared<Document>();
    document->version = job.version;
    nlohmann::json json = jobDetailJson(store, job, now);
    if (running) {
      document->json = std::move(json);
    } else {
      document->text = renderJson(json);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    auto [it, inserted] = documents_.insert_or_assign(job.id, document);
    if (inserted) {
      order_.push_back(job.id);
      if (order_.size() > capacity_) {
        documents_.erase(order_.front());
        order_.pop_front();
      }
    }
  }
  if (!running) return document->text;
  std::lock_guard<std::mutex> lock(document->mutex);
  document->json["progress"]["elapsed_seconds"] = now - job.started_at;
  return renderJson(document->json);
}

}  // namespace gaitopt::server
