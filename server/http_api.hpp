// gaitoptd's HTTP/JSON API, versioned under /v1 (api/openapi.yaml describes every route and is
// served at /v1/openapi.yaml):
//   POST   /v1/jobs                       submit a job (202 + Location; Idempotency-Key)
//   GET    /v1/jobs                       newest first: ?status=&limit=&cursor=
//   GET    /v1/jobs/{id}                  status, timestamps, live progress, history
//   DELETE /v1/jobs/{id}                  cancel: queued at once, running within about 1 s
//   GET    /v1/jobs/{id}/result           the result JSON, ?format=csv for the trajectory
//   GET    /v1/jobs/{id}/poses            the stick figure's world positions, per sample
//   GET    /v1/jobs/{id}/plots/{name}.svg the figures of `gaitopt solve --plots`
//   GET    /v1/models, /v1/models/{name}  the bundled models
//   GET    /healthz, /metrics             liveness, Prometheus text
//   GET    /, /web/{file}                 the web page (server/web/), without the token
// Every error is {"error": {"code", "message", "field"}}. Each handler is named after its
// operationId in api/openapi.yaml; they live in http_api.cpp (service), http_jobs.cpp,
// http_models.cpp and http_web.cpp.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <random>
#include <string>

#include "api/model_catalog.hpp"
#include "server/job_document_cache.hpp"
#include "server/job_observer.hpp"
#include "server/job_store.hpp"
#include "server/server_metrics.hpp"
#include "server/solver_pool.hpp"

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace gaitopt::server {

struct HttpOptions {
  std::size_t max_body_bytes = 8u << 20;  // larger bodies get 413
  std::string auth_token;  // when set, every route but /healthz and the web page needs it
};

class HttpApi {
 public:
  // Submissions get 503 while `queue_capacity` jobs are queued in the store (on every server
  // sharing it).
  HttpApi(JobStore& store, std::size_t queue_capacity, SolverPool& pool, ServerMetrics& metrics,
          const api::ModelCatalog& catalog, HttpOptions options, JobObserver* observer = nullptr);
  // Installs the routes, the error shapes, authentication and request counting.
  void mount(httplib::Server& server);

 private:
  using Handler = void (HttpApi::*)(const httplib::Request&, httplib::Response&);

  // True when it answered (401) and routing must stop.
  bool refuseUnauthorized(const httplib::Request& req, httplib::Response& res) const;

  // service
  void getHealth(const httplib::Request& req, httplib::Response& res);
  void getMetrics(const httplib::Request& req, httplib::Response& res);
  void getOpenApi(const httplib::Request& req, httplib::Response& res);
  // jobs
  void submitJob(const httplib::Request& req, httplib::Response& res);
  void listJobs(const httplib::Request& req, httplib::Response& res);
  void getJob(const httplib::Request& req, httplib::Response& res);
  void cancelJob(const httplib::Request& req, httplib::Response& res);
  void getJobResult(const httplib::Request& req, httplib::Response& res);
  void getJobPoses(const httplib::Request& req, httplib::Response& res);
  void getJobPlot(const httplib::Request& req, httplib::Response& res);
  // models
  void renderModels();
  void listModels(const httplib::Request& req, httplib::Response& res);
  void getModel(const httplib::Request& req, httplib::Response& res);
  // web page
  void getWebApp(const httplib::Request& req, httplib::Response& res);
  void getWebAsset(const httplib::Request& req, httplib::Response& res);

  std::string newJobId();
  // Unique in this process, and across restarts by its random prefix.
  std::string newRequestId();

  JobStore& store_;
  const std::size_t queue_capacity_;
  SolverPool& pool_;
  ServerMetrics& metrics_;
  const api::ModelCatalog& catalog_;
  HttpOptions options_;
  JobObserver* observer_;
  // One submission at a time: the queue check and the insert agree on this server (servers
  // sharing a store may together exceed the capacity by a few jobs).
  std::mutex submit_mutex_;
  std::mt19937_64 random_;
  const std::uint32_t request_id_prefix_;
  std::atomic<std::uint64_t> request_count_{0};
  JobDocumentCache documents_;  // GET /v1/jobs/{id}
  // The bundled models' JSON, rendered once: they do not change while the server runs.
  std::string model_list_json_;
  std::map<std::string, std::string> model_json_;
};

}  // namespace gaitopt::server
