#include "server/http_api.hpp"

#include <cctype>
#include <charconv>
#include <cstdio>
#include <ctime>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "api/gait_job.hpp"
#include "api/model_json.hpp"
#include "api/openapi_document.hpp"
#include "api/result_csv.hpp"

// Last: it includes <resolv.h>, whose _res macro breaks Eigen headers included after it.
#include <httplib.h>

namespace gaitopt::server {
namespace {

using nlohmann::json;

constexpr const char* kJson = "application/json";
constexpr int kDefaultPageSize = 20;
constexpr int kMaxPageSize = 100;

// RFC 3339, UTC, milliseconds: "2026-12-14T22:31:05.123Z"; null for 0 ("not yet").
json timestamp(double unix_seconds) {
  if (unix_seconds <= 0.0) return nullptr;
  const auto whole = static_cast<std::time_t>(unix_seconds);
  const int millis = static_cast<int>((unix_seconds - static_cast<double>(whole)) * 1000.0);
  std::tm tm{};
  gmtime_r(&whole, &tm);
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, millis);
  return buf;
}

void sendJson(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(2) + "\n", kJson);
}

void sendError(httplib::Response& res, int status, const std::string& code,
               const std::string& message, const std::string& field = "") {
  sendJson(res, status, {{"error", {{"code", code}, {"message", message}, {"field", field}}}});
}

json jobJson(const JobRecord& job, double now) {
  json out;
  out["id"] = job.id;
  out["status"] = toString(job.status);
  out["created_at"] = timestamp(job.created_at);
  out["started_at"] = timestamp(job.started_at);
  out["finished_at"] = timestamp(job.finished_at);
  out["attempts"] = job.attempts;
  out["cancel_requested"] = job.cancel_requested;
  if (job.status == JobStatus::kRunning) {
    json p = {{"elapsed_seconds", now - job.started_at}};
    if (job.progress) {
      p["iteration"] = job.progress->iteration;
      p["energy_J"] = job.progress->energy_J;
      p["objective"] = job.progress->objective;
      p["gradient_norm"] = job.progress->gradient_norm;
      p["continuity_residual"] = job.progress->residual;
    } else {
      p["iteration"] = nullptr;  // restoring the initial guess's take-off continuity
    }
    out["progress"] = p;
  } else {
    out["progress"] = nullptr;
  }
  out["termination"] = job.termination.empty() ? json(nullptr) : json(job.termination);
  out["error"] = job.error_code.empty()
                     ? json(nullptr)
                     : json{{"code", job.error_code}, {"message", job.error_message}};
  json links = {{"self", "/v1/jobs/" + job.id}};
  if (job.has_result) links["result"] = "/v1/jobs/" + job.id + "/result";
  out["links"] = links;
  return out;
}

// A job's JSON with its history and figure links (GET /v1/jobs/{id}).
json jobDetailJson(JobStore& store, const JobRecord& job, double now) {
  json out = jobJson(job, now);
  out["spec"] = json::parse(job.spec, nullptr, false);  // validated when it was submitted
  json history = json::array();
  for (const StatusChange& c : store.history(job.id))
    history.push_back(
        {{"status", toString(c.status)}, {"at", timestamp(c.at)}, {"reason", c.reason}});
  out["history"] = history;
  json plots = json::array();
  for (const std::string& name : store.figureNames(job.id))
    plots.push_back("/v1/jobs/" + job.id + "/plots/" + name + ".svg");
  out["links"]["plots"] = plots;
  return out;
}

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

// Compares in time independent of where they differ, so response times do not reveal the token.
bool sameToken(const std::string& given, const std::string& token) {
  if (given.size() != token.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < given.size(); ++i)
    diff |= static_cast<unsigned char>(given[i] ^ token[i]);
  return diff == 0;
}

}  // namespace

HttpApi::HttpApi(JobStore& store, JobQueue& queue, SolverPool& pool, ServerMetrics& metrics,
                 const api::ModelCatalog& catalog, HttpOptions options, JobObserver* observer)
    : store_(store),
      queue_(queue),
      pool_(pool),
      metrics_(metrics),
      catalog_(catalog),
      options_(std::move(options)),
      observer_(observer),
      random_(std::random_device{}()) {}

std::string HttpApi::newJobId() {
  std::lock_guard<std::mutex> lock(submit_mutex_);
  char buf[24];
  std::snprintf(buf, sizeof(buf), "j%016llx", static_cast<unsigned long long>(random_()));
  return buf;
}

void HttpApi::mount(httplib::Server& server) {
  server.set_payload_max_length(options_.max_body_bytes);

  server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (options_.auth_token.empty() || req.path == "/healthz")
      return httplib::Server::HandlerResponse::Unhandled;
    const std::string header = req.get_header_value("Authorization");
    const std::string prefix = "Bearer ";
    if (header.rfind(prefix, 0) == 0 &&
        sameToken(header.substr(prefix.size()), options_.auth_token))
      return httplib::Server::HandlerResponse::Unhandled;
    res.set_header("WWW-Authenticate", "Bearer realm=\"gaitoptd\"");
    sendError(res, 401, "unauthorized",
              header.empty() ? "this server requires an Authorization: Bearer token"
                             : "the bearer token is not valid");
    return httplib::Server::HandlerResponse::Handled;
  });

  // Errors httplib raises itself (no route, a body over the limit) get the one error shape.
  server.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    if (res.status == 404) {
      sendError(res, 404, "not_found", "no route " + req.method + " " + req.path);
    } else if (res.status == 413) {
      sendError(res, 413, "body_too_large", "the request body is over the server's limit");
    } else if (res.status == 400) {
      sendError(res, 400, "bad_request", "the request is malformed");
    } else {
      sendError(res, res.status, "http_error", "HTTP error " + std::to_string(res.status));
    }
  });
  server.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
        std::string what = "unknown error";
        try {
          std::rethrow_exception(ep);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        std::fprintf(stderr, "gaitoptd: request failed: %s\n", what.c_str());
        sendError(res, 500, "internal_error", what);
      });
  server.set_logger([this](const httplib::Request&, const httplib::Response& res) {
    metrics_.countRequest(res.status);
  });

  server.Get("/healthz", [](const httplib::Request&, httplib::Response& res) {
    sendJson(res, 200, {{"status", "ok"}});
  });
  server.Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(
        metrics_.render(queue_.size(), queue_.capacity(), pool_.running(), pool_.workers()),
        "text/plain; version=0.0.4; charset=utf-8");
  });
  server.Get("/v1/openapi.yaml", [](const httplib::Request&, httplib::Response& res) {
    const std::string_view doc = api::openapiYaml();
    res.set_content(doc.data(), doc.size(), "application/yaml");
  });

  server.Post("/v1/jobs", [this](const httplib::Request& req, httplib::Response& res) {
    if (!isJsonContentType(req.get_header_value("Content-Type"))) {
      sendError(res, 415, "unsupported_media_type",
                "the job must be sent as Content-Type: application/json (got '" +
                    req.get_header_value("Content-Type") + "')");
      return;
    }
    try {
      const api::GaitJob job = api::parseJob(req.body, catalog_);
      api::makeProblem(job);  // contacts, mirror map and base checked as `gaitopt check` does
    } catch (const api::ApiError& e) {
      sendError(res, 400, e.code(), e.what(), e.field());
      return;
    }
    const std::string key = req.get_header_value("Idempotency-Key");
    if (key.size() > 200) {
      sendError(res, 400, "invalid_header", "Idempotency-Key: at most 200 characters",
                "Idempotency-Key");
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
      if (queue_.full()) {
        res.set_header("Retry-After", "30");
        sendError(res, 503, "queue_full",
                  "the job queue is full (" + std::to_string(queue_.capacity()) +
                      " jobs); try again later");
        return;
      }
      bool inserted = false;
      stored = store_.insert(job, inserted);
      if (inserted) {
        if (observer_)
          observer_->statusChanged(stored->id, JobStatus::kQueued, stored->created_at, "");
        queue_.push(stored->id);
      }
    }
    if (stored->id != job.id) {
      if (json::parse(stored->spec, nullptr, false) != json::parse(req.body, nullptr, false)) {
        sendError(res, 409, "idempotency_key_reused",
                  "Idempotency-Key '" + key + "' was used for job " + stored->id +
                      " with a different body",
                  "Idempotency-Key");
        return;
      }
      res.set_header("Idempotent-Replayed", "true");
    }
    res.set_header("Location", "/v1/jobs/" + stored->id);
    sendJson(res, 202, jobJson(*stored, unixNow()));
  });

  server.Get("/v1/jobs", [this](const httplib::Request& req, httplib::Response& res) {
    for (const auto& [name, value] : req.params) {
      if (name != "status" && name != "limit" && name != "cursor") {
        sendError(res, 400, "invalid_query",
                  name + ": unknown query parameter (status, limit, cursor)", name);
        return;
      }
    }
    std::optional<JobStatus> status;
    if (req.has_param("status")) {
      status = parseJobStatus(req.get_param_value("status"));
      if (!status) {
        sendError(res, 400, "invalid_query",
                  "status: must be queued, running, succeeded, failed or cancelled", "status");
        return;
      }
    }
    int limit = kDefaultPageSize;
    if (req.has_param("limit")) {
      const auto v = parseInteger(req.get_param_value("limit"));
      if (!v || *v < 1 || *v > kMaxPageSize) {
        sendError(res, 400, "invalid_query",
                  "limit: must be an integer in [1, " + std::to_string(kMaxPageSize) + "]",
                  "limit");
        return;
      }
      limit = static_cast<int>(*v);
    }
    std::optional<std::int64_t> before;
    if (req.has_param("cursor")) {
      const auto v = parseInteger(req.get_param_value("cursor"));
      if (!v || *v < 1) {
        sendError(res, 400, "invalid_query", "cursor: not a cursor this server returned", "cursor");
        return;
      }
      before = *v;
    }
    const JobPage page = store_.list(status, before, limit);
    const double now = unixNow();
    json jobs = json::array();
    for (const JobRecord& j : page.jobs) jobs.push_back(jobJson(j, now));
    sendJson(res, 200,
             {{"jobs", jobs},
              {"next_cursor", page.next ? json(std::to_string(*page.next)) : json(nullptr)}});
  });

  const std::string job_path = R"(/v1/jobs/([A-Za-z0-9_-]+))";
  auto findJob = [this](const httplib::Request& req,
                        httplib::Response& res) -> std::optional<JobRecord> {
    auto job = store_.find(req.matches[1]);
    if (!job) sendError(res, 404, "not_found", "no job " + std::string(req.matches[1]));
    return job;
  };

  server.Get(job_path, [this, findJob](const httplib::Request& req, httplib::Response& res) {
    if (const auto job = findJob(req, res))
      sendJson(res, 200, jobDetailJson(store_, *job, unixNow()));
  });

  server.Delete(job_path, [this, findJob](const httplib::Request& req, httplib::Response& res) {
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
        if (const auto job = findJob(req, res)) sendJson(res, 200, jobJson(*job, unixNow()));
        return;
      case SolverPool::CancelResult::kStopping:
        if (const auto job = findJob(req, res)) sendJson(res, 202, jobJson(*job, unixNow()));
        return;
    }
  });

  server.Get(
      job_path + "/result", [this, findJob](const httplib::Request& req, httplib::Response& res) {
        const auto job = findJob(req, res);
        if (!job) return;
        const std::string format = req.has_param("format") ? req.get_param_value("format") : "json";
        if (format != "json" && format != "csv") {
          sendError(res, 400, "invalid_query", "format: must be json or csv", "format");
          return;
        }
        if (!isFinished(job->status)) {
          sendError(res, 409, "not_finished",
                    "job " + job->id + " is " + toString(job->status) +
                        ": its result exists once it has finished");
          return;
        }
        const auto result = store_.result(job->id);
        if (!result) {
          sendError(res, 404, "no_result",
                    "job " + job->id + " " + toString(job->status) + " without a result" +
                        (job->error_message.empty() ? "" : ": " + job->error_message));
          return;
        }
        if (format == "csv") {
          res.set_content(api::resultCsv(*result), "text/csv; charset=utf-8");
        } else {
          res.set_content(*result, kJson);
        }
      });

  server.Get(job_path + R"(/plots/([a-z_]+)\.svg)",
             [this, findJob](const httplib::Request& req, httplib::Response& res) {
               const auto job = findJob(req, res);
               if (!job) return;
               const auto svg = store_.figure(job->id, req.matches[2]);
               if (!svg) {
                 sendError(res, 404, "not_found",
                           "job " + job->id + " has no figure " + std::string(req.matches[2]) +
                               (job->has_result ? "" : " (it has no result)"));
                 return;
               }
               res.set_content(*svg, "image/svg+xml");
             });

  // The bundled models, described once: they do not change while the server runs.
  json models = json::array();
  auto descriptions = std::make_shared<std::map<std::string, json>>();
  for (const api::BundledModel& m : catalog_.models()) {
    json d = api::describeModel(catalog_, m);
    models.push_back({{"name", m.name},
                      {"description", m.description},
                      {"links", {{"self", "/v1/models/" + m.name}}}});
    (*descriptions)[m.name] = std::move(d);
  }
  server.Get("/v1/models", [models](const httplib::Request&, httplib::Response& res) {
    sendJson(res, 200, {{"models", models}});
  });
  server.Get(R"(/v1/models/([A-Za-z0-9_.-]+))", [descriptions](const httplib::Request& req,
                                                               httplib::Response& res) {
    const auto it = descriptions->find(req.matches[1]);
    if (it == descriptions->end()) {
      sendError(res, 404, "not_found",
                "no bundled model " + std::string(req.matches[1]) + " (GET /v1/models)", "name");
      return;
    }
    sendJson(res, 200, it->second);
  });

  // 405 with Allow for the known paths and the other methods.
  const std::vector<std::pair<std::string, std::string>> allowed = {
      {"/healthz", "GET"},
      {"/metrics", "GET"},
      {"/v1/openapi.yaml", "GET"},
      {"/v1/jobs", "GET, POST"},
      {job_path, "GET, DELETE"},
      {job_path + "/result", "GET"},
      {job_path + R"(/plots/([a-z_]+)\.svg)", "GET"},
      {"/v1/models", "GET"},
      {R"(/v1/models/([A-Za-z0-9_.-]+))", "GET"}};
  for (const auto& [pattern, allow] : allowed) {
    auto refuse = [allow = allow](const httplib::Request& req, httplib::Response& res) {
      res.set_header("Allow", allow);
      sendError(res, 405, "method_not_allowed",
                req.method + " is not allowed on " + req.path + " (allowed: " + allow + ")");
    };
    if (allow.find("POST") == std::string::npos) server.Post(pattern, refuse);
    if (allow.find("DELETE") == std::string::npos) server.Delete(pattern, refuse);
    server.Put(pattern, refuse);
    server.Patch(pattern, refuse);
  }
}

}  // namespace gaitopt::server
