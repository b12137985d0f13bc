#include "clients/remote_commands.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "api/model_catalog.hpp"

// Last: it includes <resolv.h>, whose _res macro breaks Eigen headers included after it.
#include <httplib.h>

namespace gaitopt::clients {
namespace {

using nlohmann::json;

constexpr int kOk = 0;
constexpr int kFailed = 1;
constexpr int kBadInput = 2;
constexpr int kTimedOut = 3;

struct Reply {
  int status = 0;  // 0: no answer
  std::string body;
  std::string content_type;
  std::string error;  // transport error, when status is 0
};

class Connection {
 public:
  explicit Connection(const ServerAccess& server) : url_(server.url), client_(server.url) {
    client_.set_connection_timeout(std::chrono::seconds(5));
    client_.set_tcp_nodelay(true);  // small requests: no 40 ms Nagle / delayed-ACK stalls
    client_.set_read_timeout(std::chrono::seconds(60));
    if (!server.token.empty()) client_.set_bearer_token_auth(server.token);
  }
  Reply get(const std::string& path) { return reply(client_.Get(path)); }
  Reply post(const std::string& path, const std::string& body, const httplib::Headers& headers) {
    return reply(client_.Post(path, headers, body, "application/json"));
  }
  Reply del(const std::string& path) { return reply(client_.Delete(path)); }
  const std::string& url() const { return url_; }

 private:
  Reply reply(const httplib::Result& r) {
    Reply out;
    if (!r) {
      out.error = "cannot reach gaitoptd at " + url_ + ": " + httplib::to_string(r.error());
      return out;
    }
    out.status = r->status;
    out.body = r->body;
    out.content_type = r->get_header_value("Content-Type");
    return out;
  }
  std::string url_;
  httplib::Client client_;
};

// Prints the reply's error and returns the exit code it means.
int reportError(const Reply& r) {
  if (r.status == 0) {
    std::fprintf(stderr, "gaitopt: %s\n", r.error.c_str());
    return kFailed;
  }
  const json body = json::parse(r.body, nullptr, false);
  std::string message = r.body;
  if (body.is_object() && body.contains("error")) message = body["error"].value("message", r.body);
  std::fprintf(stderr, "gaitopt: HTTP %d: %s\n", r.status, message.c_str());
  return r.status == 400 || r.status == 413 || r.status == 415 || r.status == 404 ? kBadInput
                                                                                  : kFailed;
}

std::string text(const json& v) { return v.is_null() ? "-" : v.get<std::string>(); }

void printJob(const json& j) {
  std::printf("job          %s\n", text(j["id"]).c_str());
  std::printf("status       %s\n", text(j["status"]).c_str());
  std::printf("created      %s\n", text(j["created_at"]).c_str());
  std::printf("started      %s\n", text(j["started_at"]).c_str());
  std::printf("finished     %s\n", text(j["finished_at"]).c_str());
  std::printf("attempts     %d\n", j["attempts"].get<int>());
  if (j["progress"].is_object()) {
    const json& p = j["progress"];
    if (p["iteration"].is_null()) {
      std::printf("progress     restoring take-off continuity, %.1f s\n",
                  p["elapsed_seconds"].get<double>());
    } else {
      std::printf("progress     iteration %d, E %.5f J, |grad| %.3e, continuity %.3e, %.1f s\n",
                  p["iteration"].get<int>(), p["energy_J"].get<double>(),
                  p["gradient_norm"].get<double>(), p["continuity_residual"].get<double>(),
                  p["elapsed_seconds"].get<double>());
    }
  }
  if (!j["termination"].is_null()) std::printf("termination  %s\n", text(j["termination"]).c_str());
  if (!j["error"].is_null())
    std::printf("error        %s: %s\n", text(j["error"]["code"]).c_str(),
                text(j["error"]["message"]).c_str());
  if (j["links"].contains("result"))
    std::printf("result       %s\n", text(j["links"]["result"]).c_str());
}

// How far the gradient has fallen toward the solver's convergence test, in [0, 1]: an estimate
// on a log scale from the first gradient seen, as the test is relative to the initial one.
double convergenceFraction(double first, double now, double tolerance) {
  if (!(first > 0.0) || !(now > 0.0)) return 0.0;
  const double f = std::log(first / now) / std::log(1.0 / tolerance);
  return std::clamp(f, 0.0, 1.0);
}

}  // namespace

int submitJob(const ServerAccess& server, const std::string& job_file,
              const std::string& idempotency_key) {
  std::string body;
  try {
    body = api::readTextFile(job_file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gaitopt: %s\n", e.what());
    return kBadInput;
  }
  httplib::Headers headers;
  if (!idempotency_key.empty()) headers.emplace("Idempotency-Key", idempotency_key);
  Connection c(server);
  const Reply r = c.post("/v1/jobs", body, headers);
  if (r.status != 202) return reportError(r);
  const json j = json::parse(r.body);
  std::printf("%s\n", j["id"].get<std::string>().c_str());
  return kOk;
}

int showStatus(const ServerAccess& server, const std::string& id, bool raw_json) {
  Connection c(server);
  const Reply r = c.get("/v1/jobs/" + id);
  if (r.status != 200) return reportError(r);
  if (raw_json) {
    std::printf("%s", r.body.c_str());
  } else {
    printJob(json::parse(r.body));
  }
  return kOk;
}

int waitForJob(const ServerAccess& server, const std::string& id, double timeout_seconds,
               bool quiet) {
  Connection c(server);
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  const auto start = std::chrono::steady_clock::now();
  double first_gradient = 0.0;
  int last_iteration = -1;
  for (;;) {
    const Reply r = c.get("/v1/jobs/" + id);
    if (r.status != 200) return reportError(r);
    const json j = json::parse(r.body);
    const std::string status = j["status"];
    if (status == "succeeded" || status == "failed" || status == "cancelled") {
      if (!quiet && tty) std::fprintf(stderr, "\r%-100s\r", "");
      std::printf("%s %s", id.c_str(), status.c_str());
      if (!j["error"].is_null())
        std::printf(": %s", j["error"]["message"].get<std::string>().c_str());
      std::printf("\n");
      return status == "succeeded" ? kOk : kFailed;
    }
    if (!quiet && j["progress"].is_object()) {
      const json& p = j["progress"];
      char line[160];
      if (p["iteration"].is_null()) {
        std::snprintf(line, sizeof(line), "%s running: restoring take-off continuity  %6.1f s",
                      id.c_str(), p["elapsed_seconds"].get<double>());
      } else {
        const double g = p["gradient_norm"].get<double>();
        if (first_gradient == 0.0) first_gradient = g;
        const double tol = j["spec"].value("/solver/gradient_tolerance"_json_pointer, 1e-2);
        const int filled =
            static_cast<int>(std::lround(30 * convergenceFraction(first_gradient, g, tol)));
        std::snprintf(line, sizeof(line), "[%-30s] iteration %4d  E %10.5f J  |c| %8.2e  %6.1f s",
                      std::string(filled, '#').c_str(), p["iteration"].get<int>(),
                      p["energy_J"].get<double>(), p["continuity_residual"].get<double>(),
                      p["elapsed_seconds"].get<double>());
      }
      const int iteration = p["iteration"].is_null() ? 0 : p["iteration"].get<int>();
      if (tty) {
        std::fprintf(stderr, "\r%-100s", line);
      } else if (iteration != last_iteration) {
        std::fprintf(stderr, "%s\n", line);  // one line per iteration when not on a terminal
      }
      last_iteration = iteration;
    } else if (!quiet && status == "queued" && last_iteration != -2) {
      std::fprintf(stderr, tty ? "\r%s queued" : "%s queued\n", id.c_str());
      last_iteration = -2;
    }
    std::fflush(stderr);
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (timeout_seconds > 0.0 && waited > timeout_seconds) {
      if (!quiet && tty) std::fprintf(stderr, "\n");
      std::fprintf(stderr, "gaitopt: job %s still %s after %.0f s\n", id.c_str(), status.c_str(),
                   timeout_seconds);
      return kTimedOut;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
}

int fetchResult(const ServerAccess& server, const std::string& id, const std::string& output,
                bool csv) {
  Connection c(server);
  const Reply r = c.get("/v1/jobs/" + id + "/result" + (csv ? "?format=csv" : ""));
  if (r.status != 200) return reportError(r);
  if (output.empty()) {
    std::fwrite(r.body.data(), 1, r.body.size(), stdout);
    return kOk;
  }
  const std::string tmp = output + ".tmp";
  std::ofstream out(tmp, std::ios::binary);
  out << r.body;
  out.close();
  if (!out || std::rename(tmp.c_str(), output.c_str()) != 0) {
    std::remove(tmp.c_str());
    std::fprintf(stderr, "gaitopt: cannot write %s\n", output.c_str());
    return kFailed;
  }
  std::fprintf(stderr, "result of %s written to %s\n", id.c_str(), output.c_str());
  return kOk;
}

int cancelJob(const ServerAccess& server, const std::string& id) {
  Connection c(server);
  const Reply r = c.del("/v1/jobs/" + id);
  if (r.status != 200 && r.status != 202) return reportError(r);
  std::printf("%s %s\n", id.c_str(),
              r.status == 200 ? "cancelled" : "cancelling (its solver stops within a second)");
  return kOk;
}

int listJobs(const ServerAccess& server, const std::string& status, int limit) {
  Connection c(server);
  std::string path = "/v1/jobs?limit=" + std::to_string(limit);
  if (!status.empty()) path += "&status=" + status;
  const Reply r = c.get(path);
  if (r.status != 200) return reportError(r);
  const json page = json::parse(r.body);
  std::printf("%-18s %-10s %-24s %-24s %s\n", "ID", "STATUS", "CREATED", "FINISHED", "ERROR");
  for (const json& j : page["jobs"]) {
    std::printf("%-18s %-10s %-24s %-24s %s\n", text(j["id"]).c_str(), text(j["status"]).c_str(),
                text(j["created_at"]).c_str(), text(j["finished_at"]).c_str(),
                j["error"].is_null() ? "" : text(j["error"]["code"]).c_str());
  }
  if (!page["next_cursor"].is_null())
    std::printf("(more: GET %s/v1/jobs?cursor=%s)\n", c.url().c_str(),
                text(page["next_cursor"]).c_str());
  return kOk;
}

}  // namespace gaitopt::clients
