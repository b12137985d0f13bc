// The jobs resource: submit, list, get, cancel, and a finished job's result, poses and
// figures. The JSON of a job is job_json's.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "api/gait_job.hpp"
#include "api/result_csv.hpp"
#include "api/step_poses.hpp"
#include "server/http_api.hpp"
#include "server/http_response.hpp"
#include "server/job_json.hpp"

// Last: it includes <resolv.h>, whose _res macro breaks Eigen headers included after it.
#include <httplib.h>

namespace gaitopt::server {
namespace {

using nlohmann::json;

constexpr int kDefaultPageSize = 20;
constexpr int kMaxPageSize = 100;
constexpr std::size_t kMaxIdempotencyKey = 200;

bool isJsonContentType(const std::string& value) {
  const std::string type = value.substr(0, value.find(';'));
  std::string trimmed;
  for (char c : type)
    if (c != ' ' && c != '\t') trimmed += static_cast<char>(std::tolower(c));
  return trimmed == "application/json";
}

std::optional<long long> parseInteger(const std::string& text) {
  long long v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

// The job the path's first capture names, or a 404 already sent.
std::optional<JobRecord> findJob(JobStore& store, const httplib::Request& req,
                                 httplib::Response& res) {
  auto job = store.find(req.matches[1]);
  if (!job) sendError(res, 404, "not_found", "no job " + std::string(req.matches[1]));
  return job;
}

// A finished job's result JSON, or a 409 (still queued or running) or 404 (finished without
// one) already sent.
std::optional<std::string> findResult(JobStore& store, const JobRecord& job,
                                      httplib::Response& res) {
  if (!isFinished(job.status)) {
    sendError(res, 409, "not_finished",
              "job " + job.id + " is " + toString(job.status) +
                  ": its result exists once it has finished");
    return std::nullopt;
  }
  auto result = store.result(job.id);
  if (!result) {
    sendError(res, 404, "no_result",
              "job " + job.id + " " + toString(job.status) + " without a result" +
                  (job.error_message.empty() ? "" : ": " + job.error_message));
  }
  return result;
}

// The page GET /v1/jobs asks for, or a 400 already sent.
struct PageQuery {
  std::optional<JobStatus> status;
  std::optional<std::int64_t> before;
  int limit = kDefaultPageSize;
};

std::optional<PageQuery> parsePageQuery(const httplib::Request& req, httplib::Response& res) {
  for (const auto& [name, value] : req.params) {
    if (name != "status" && name != "limit" && name != "cursor") {
      sendError(res, 400, "invalid_query",
                name + ": unknown query parameter (status, limit, cursor)", name);
      return std::nullopt;
    }
  }
  PageQuery query;
  if (req.has_param("status")) {
    query.status = parseJobStatus(req.get_param_value("status"));
    if (!query.status) {
      sendError(res, 400, "invalid_query",
                "status: must be queued, running, succeeded, failed or cancelled", "status");
      return std::nullopt;
    }
  }
  if (req.has_param("limit")) {
    const auto v = parseInteger(req.get_param_value("limit"));
    if (!v || *v < 1 || *v > kMaxPageSize) {
      sendError(res, 400, "invalid_query",
                "limit: must be an integer in [1, " + std::to_string(kMaxPageSize) + "]", "limit");
      return std::nullopt;
    }
    query.limit = static_cast<int>(*v);
  }
  if (req.has_param("cursor")) {
    const auto v = parseInteger(req.get_param_value("cursor"));
    if (!v || *v < 1) {
      sendError(res, 400, "invalid_query", "cursor: not a cursor this server returned", "cursor");
      return std::nullopt;
    }
    query.before = *v;
  }
  return query;
}

}  // namespace

std::string HttpApi::newJobId() {
  std::lock_guard<std::mutex> lock(submit_mutex_);
  char buf[24];
  std::snprintf(buf, sizeof(buf), "j%016llx", static_cast<unsigned long long>(random_()));
  return buf;
}

void HttpApi::submitJob(const httplib::Request& req, httplib::Response& res) {
  if (!isJsonContentType(req.get_header_value("Content-Type"))) {
    sendError(res, 415, "unsupported_media_type",
              "the job must be sent as Content-Type: application/json (got '" +
                  req.get_header_value("Content-Type") + "')");
    return;
  }
  const std::string key = req.get_header_value("Idempotency-Key");
  // Printable ASCII, as the header's specification has it: the key is stored and quoted back.
  const bool printable =
      std::all_of(key.begin(), key.end(), [](char c) { return c >= 0x20 && c < 0x7f; });
  if (key.size() > kMaxIdempotencyKey || !printable) {
    sendError(res, 400, "invalid_header",
              "Idempotency-Key: at most " + std::to_string(kMaxIdempotencyKey) +
                  " printable ASCII characters",
              "Idempotency-Key");
    return;
  }
  try {
    // Nothing is stored for a job that would fail at once: parseJob checks it whole, its
    // problem included, as `gaitopt check` does.
    api::parseJob(req.body, catalog_);
  } catch (const api::ApiError& e) {
    sendError(res, 400, e.code(), e.what(), e.field());
    return;
  }
  JobRecord job;
  job.id = newJobId();
  job.spec = req.body;
  job.idempotency_key = key;
  job.created_at = unixNow();
  std::lock_guard<std::mutex> lock(submit_mutex_);
  // A retried submission gets its job back, even when the queue is full: it adds nothing.
  std::optional<JobRecord> stored;
  if (!key.empty()) stored = store_.findByIdempotencyKey(key);
  if (!stored) {
    if (store_.queuedCount() >= static_cast<std::int64_t>(queue_capacity_)) {
      res.set_header("Retry-After", "30");
      sendError(
          res, 503, "queue_full",
          "the job queue is full (" + std::to_string(queue_capacity_) + " jobs); try again later");
      return;
    }
    bool inserted = false;
    stored = store_.insert(job, inserted);
    if (inserted) {
      if (observer_)
        observer_->statusChanged(stored->id, JobStatus::kQueued, stored->created_at, "");
      pool_.jobQueued();
    }
  }
  if (stored->id != job.id) {
    if (json::parse(stored->spec, nullptr, false) != json::parse(req.body, nullptr, false)) {
      sendError(
          res, 409, "idempotency_key_reused",
          "Idempotency-Key '" + key + "' was used for job " + stored->id + " with a different body",
          "Idempotency-Key");
      return;
    }
    res.set_header("Idempotent-Replayed", "true");
  }
  res.set_header("Location", "/v1/jobs/" + stored->id);
  sendJson(res, 202, jobJson(*stored, unixNow()));
}

void HttpApi::listJobs(const httplib::Request& req, httplib::Response& res) {
  const std::optional<PageQuery> query = parsePageQuery(req, res);
  if (!query) return;
  const JobPage page = store_.list(query->status, query->before, query->limit);
  const double now = unixNow();
  json jobs = json::array();
  for (const JobRecord& j : page.jobs) jobs.push_back(jobJson(j, now));
  sendJson(res, 200,
           {{"jobs", jobs},
            {"next_cursor", page.next ? json(std::to_string(*page.next)) : json(nullptr)}});
}

void HttpApi::getJob(const httplib::Request& req, httplib::Response& res) {
  if (const auto job = findJob(store_, req, res)) {
    res.status = 200;
    res.set_content(documents_.detail(store_, *job, unixNow()), kJsonType);
  }
}

void HttpApi::cancelJob(const httplib::Request& req, httplib::Response& res) {
  const std::string id = req.matches[1];
  switch (pool_.cancel(id)) {
    case SolverPool::CancelResult::kNotFound:
      sendError(res, 404, "not_found", "no job " + id);
      return;
    case SolverPool::CancelResult::kFinished: {
      const auto job = store_.find(id);
      sendError(res, 409, "already_finished",
                "job " + id + " has finished (" + toString(job->status) + "): nothing to cancel");
      return;
    }
    case SolverPool::CancelResult::kCancelled:
      if (const auto job = findJob(store_, req, res)) sendJson(res, 200, jobJson(*job, unixNow()));
      return;
    case SolverPool::CancelResult::kStopping:
      if (const auto job = findJob(store_, req, res)) sendJson(res, 202, jobJson(*job, unixNow()));
      return;
  }
}

void HttpApi::getJobResult(const httplib::Request& req, httplib::Response& res) {
  // The request is checked before the store is asked.
  const std::string format = req.has_param("format") ? req.get_param_value("format") : "json";
  if (format != "json" && format != "csv") {
    sendError(res, 400, "invalid_query", "format: must be json or csv", "format");
    return;
  }
  const auto job = findJob(store_, req, res);
  if (!job) return;
  const auto result = findResult(store_, *job, res);
  if (!result) return;
  if (format == "csv") {
    res.set_content(api::resultCsv(*result), "text/csv; charset=utf-8");
  } else {
    res.set_content(*result, kJsonType);
  }
}

void HttpApi::getJobPoses(const httplib::Request& req, httplib::Response& res) {
  const auto job = findJob(store_, req, res);
  if (!job) return;
  const auto result = findResult(store_, *job, res);
  if (!result) return;
  // The stored spec parsed once more: its Model is the one the result was solved on. It was
  // valid at submission, so an error here is the server's (a 500), not the request's.
  const api::GaitJob parsed = api::parseJob(job->spec, catalog_);
  res.set_content(api::stepPosesJson(parsed, *result), kJsonType);
}

void HttpApi::getJobPlot(const httplib::Request& req, httplib::Response& res) {
  const auto job = findJob(store_, req, res);
  if (!job) return;
  const auto svg = store_.figure(job->id, req.matches[2]);
  if (!svg) {
    sendError(res, 404, "not_found",
              "job " + job->id + " has no figure " + std::string(req.matches[2]) +
                  (job->has_result ? "" : " (it has no result)"));
    return;
  }
  res.set_content(*svg, "image/svg+xml");
}

}  // namespace gaitopt::server
