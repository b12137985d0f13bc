// The routes' wiring, authentication, the error shapes of httplib's own errors, and the service
// resource (health, metrics, the OpenAPI document). Jobs: http_jobs.cpp; models:
// http_models.cpp.
#include "server/http_api.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <exception>
#include <map>
#include <set>
#include <string_view>
#include <utility>

#include "api/openapi_document.hpp"
#include "server/http_response.hpp"

// Last: it includes <resolv.h>, whose _res macro breaks Eigen headers included after it.
#include <httplib.h>

namespace gaitopt::server {
namespace {

// Compares in time independent of where they differ, so response times do not reveal the token.
bool sameToken(const std::string& given, const std::string& token) {
  if (given.size() != token.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < given.size(); ++i)
    diff |= static_cast<unsigned char>(given[i] ^ token[i]);
  return diff == 0;
}

constexpr const char* kRequestIdHeader = "X-Request-Id";

// The client's own request id, when it is a short token that is safe to log and echo.
bool usableRequestId(const std::string& id) {
  return !id.empty() && id.size() <= 128 && std::all_of(id.begin(), id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' ||
           c == ':';
  });
}

// Errors httplib raises itself (no route, a body over the limit) get the one error shape.
void sendHttpError(const httplib::Request& req, httplib::Response& res) {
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
}

// A handler that throws is a bug in gaitoptd (bad input is answered 4xx by the handlers):
// logged with the request's id, which the client also gets, so the two can be matched.
// A store that cannot be written or read now (disk full, read-only, I/O error) is not a bug:
// 503 with the reason, and the client may retry; the transaction was rolled back whole.
void sendException(const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
  std::string what = "unknown error";
  try {
    std::rethrow_exception(ep);
  } catch (const StoreError& e) {
    if (e.unavailable()) {
      std::fprintf(stderr, "gaitoptd: request %s (%s %s): %s\n",
                   res.get_header_value(kRequestIdHeader).c_str(), req.method.c_str(),
                   req.path.c_str(), e.what());
      res.set_header("Retry-After", "5");
      sendError(res, 503, "store_unavailable",
                std::string("the job store cannot be used now (") + e.what() +
                    "); nothing was changed, retry shortly");
      return;
    }
    what = e.what();
  } catch (const std::exception& e) {
    what = e.what();
  } catch (...) {
  }
  const std::string id = res.get_header_value(kRequestIdHeader);
  std::fprintf(stderr, "gaitoptd: BUG: request %s (%s %s) failed: %s\n", id.c_str(),
               req.method.c_str(), req.path.c_str(), what.c_str());
  sendError(res, 500, "internal_error", "gaitoptd failed on this request (id " + id + "): " + what);
}

// Registers routes and answers the other methods on their paths with 405 and Allow, where
// httplib alone would answer 404 (no route).
class Router {
 public:
  explicit Router(httplib::Server& server) : server_(server) {}

  void get(const std::string& pattern, httplib::Server::Handler handler) {
    server_.Get(pattern, std::move(handler));
    methods_[pattern].insert("GET");
  }
  void post(const std::string& pattern, httplib::Server::Handler handler) {
    server_.Post(pattern, std::move(handler));
    methods_[pattern].insert("POST");
  }
  void del(const std::string& pattern, httplib::Server::Handler handler) {
    server_.Delete(pattern, std::move(handler));
    methods_[pattern].insert("DELETE");
  }

  // After the last route.
  void refuseOtherMethods() {
    for (const auto& [pattern, methods] : methods_) {
      std::string allow;
      for (const char* m : kMethods)
        if (methods.count(m)) allow += (allow.empty() ? "" : ", ") + std::string(m);
      auto refuse = [allow](const httplib::Request& req, httplib::Response& res) {
        res.set_header("Allow", allow);
        sendError(res, 405, "method_not_allowed",
                  req.method + " is not allowed on " + req.path + " (allowed: " + allow + ")");
      };
      if (!methods.count("GET")) server_.Get(pattern, refuse);
      if (!methods.count("POST")) server_.Post(pattern, refuse);
      if (!methods.count("PUT")) server_.Put(pattern, refuse);
      if (!methods.count("PATCH")) server_.Patch(pattern, refuse);
      if (!methods.count("DELETE")) server_.Delete(pattern, refuse);
    }
  }

 private:
  // In Allow's order.
  static constexpr const char* kMethods[] = {"GET", "POST", "PUT", "PATCH", "DELETE"};
  httplib::Server& server_;
  std::map<std::string, std::set<std::string>> methods_;  // by path pattern
};

}  // namespace

HttpApi::HttpApi(JobStore& store, std::size_t queue_capacity, SolverPool& pool,
                 ServerMetrics& metrics, const api::ModelCatalog& catalog, HttpOptions options,
                 JobObserver* observer)
    : store_(store),
      queue_capacity_(queue_capacity),
      pool_(pool),
      metrics_(metrics),
      catalog_(catalog),
      options_(std::move(options)),
      observer_(observer),
      random_(std::random_device{}()),
      request_id_prefix_(static_cast<std::uint32_t>(random_())) {
  renderModels();
}

std::string HttpApi::newRequestId() {
  char id[32];
  std::snprintf(id, sizeof(id), "%08x-%llx", request_id_prefix_,
                static_cast<unsigned long long>(++request_count_));
  return id;
}

void HttpApi::mount(httplib::Server& server) {
  server.set_payload_max_length(options_.max_body_bytes);
  // No browser guesses another type than the one sent (an SVG figure or a job's text as HTML).
  server.set_default_headers({{"X-Content-Type-Options", "nosniff"}});
  server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    const std::string& given = req.get_header_value(kRequestIdHeader);
    res.set_header(kRequestIdHeader, usableRequestId(given) ? given : newRequestId());
    return refuseUnauthorized(req, res) ? httplib::Server::HandlerResponse::Handled
                                        : httplib::Server::HandlerResponse::Unhandled;
  });
  server.set_error_handler([this](const httplib::Request& req, httplib::Response& res) {
    // Requests httplib refuses before routing (a malformed request line) have no id yet.
    if (!res.has_header(kRequestIdHeader)) res.set_header(kRequestIdHeader, newRequestId());
    sendHttpError(req, res);
  });
  server.set_exception_handler(sendException);
  server.set_logger([this](const httplib::Request&, const httplib::Response& res) {
    metrics_.countRequest(res.status);
  });

  const auto handle = [this](Handler handler) {
    return [this, handler](const httplib::Request& req, httplib::Response& res) {
      (this->*handler)(req, res);
    };
  };
  const std::string job = R"(/v1/jobs/([A-Za-z0-9_-]+))";
  Router router(server);
  router.get("/healthz", handle(&HttpApi::getHealth));
  router.get("/metrics", handle(&HttpApi::getMetrics));
  router.get("/v1/openapi.yaml", handle(&HttpApi::getOpenApi));

  router.post("/v1/jobs", handle(&HttpApi::submitJob));
  router.get("/v1/jobs", handle(&HttpApi::listJobs));
  router.get(job, handle(&HttpApi::getJob));
  router.del(job, handle(&HttpApi::cancelJob));
  router.get(job + "/result", handle(&HttpApi::getJobResult));
  router.get(job + "/poses", handle(&HttpApi::getJobPoses));
  router.get(job + R"(/plots/([a-z_]+)\.svg)", handle(&HttpApi::getJobPlot));

  router.get("/v1/models", handle(&HttpApi::listModels));
  router.get(R"(/v1/models/([A-Za-z0-9_.-]+))", handle(&HttpApi::getModel));

  router.get("/", handle(&HttpApi::getWebApp));
  router.get(R"(/web/([A-Za-z0-9_.-]+))", handle(&HttpApi::getWebAsset));
  router.refuseOtherMethods();
}

bool HttpApi::refuseUnauthorized(const httplib::Request& req, httplib::Response& res) const {
  if (options_.auth_token.empty() || req.path == "/healthz") return false;
  // The page holds no data; it asks for the token itself (http_web.cpp).
  if (req.path == "/" || req.path.rfind("/web/", 0) == 0) return false;
  const std::string header = req.get_header_value("Authorization");
  const std::string prefix = "Bearer ";
  if (header.rfind(prefix, 0) == 0 && sameToken(header.substr(prefix.size()), options_.auth_token))
    return false;
  res.set_header("WWW-Authenticate", "Bearer realm=\"gaitoptd\"");
  sendError(res, 401, "unauthorized",
            header.empty() ? "this server requires an Authorization: Bearer token"
                           : "the bearer token is not valid");
  return true;
}

void HttpApi::getHealth(const httplib::Request&, httplib::Response& res) {
  sendJson(res, 200, {{"status", "ok"}});
}

void HttpApi::getMetrics(const httplib::Request&, httplib::Response& res) {
  // The queue is the store's, shared with every server on it; the other figures are this
  // server's own, and are served while the store is away.
  std::optional<std::size_t> depth;
  try {
    depth = static_cast<std::size_t>(store_.queuedCount());
  } catch (const StoreError& e) {
    if (!e.unavailable()) throw;
  }
  res.set_content(metrics_.render(depth, queue_capacity_, pool_.running(), pool_.workers()),
                  "text/plain; version=0.0.4; charset=utf-8");
}

void HttpApi::getOpenApi(const httplib::Request&, httplib::Response& res) {
  const std::string_view doc = api::openapiYaml();
  res.set_content(doc.data(), doc.size(), "application/yaml");
}

}  // namespace gaitopt::server
