// gaitoptd's HTTP request path in-process, on any bytes: cpp-httplib's own request parser,
// router and error handling (httplib::Server::process_request) with gaitoptd's real routes
// and handlers (server::HttpApi), its SQLite store on a temporary file, its queue and a
// solver pool whose stand-in executor finishes each job at once. The input is what a client
// sends on one connection: up to kRequestsPerConnection requests, kept alive as httplib would.
// Two jobs are in the store from the start, so the fuzzer can reach the per-job routes: a
// finished one with the documents of a real (unsolved) five-link step, and one queued, which the
// stand-in solver runs.
// A crash, a sanitizer report or a 500 (an exception a handler let through) is a finding.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>

#include "api/gait_job.hpp"
#include "api/model_catalog.hpp"
#include "api/result_json.hpp"
#include "api/step_figures.hpp"
#include "core/result/step_sampler.hpp"
#include "server/http_api.hpp"
#include "server/server_metrics.hpp"
#include "server/solver_pool.hpp"
#include "server/sqlite_job_store.hpp"
#include "tests/fuzz/fuzz_check.hpp"

// Last: it includes <resolv.h>, whose _res macro breaks Eigen headers included after it.
#include <httplib.h>

namespace {

using namespace gaitopt;
using gaitopt::fuzz::check;

constexpr int kRequestsPerConnection = 4;
// The token every seed request carries; requests without it exercise the 401 path.
constexpr const char* kToken = "fuzz-token";

// One connection's bytes from the client; what the server writes back is kept.
class MemoryStream : public httplib::Stream {
 public:
  MemoryStream(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  bool is_readable() const override { return pos_ < size_; }
  bool is_writable() const override { return true; }
  ssize_t read(char* ptr, std::size_t size) override {
    const std::size_t n = std::min(size, size_ - pos_);
    std::memcpy(ptr, data_ + pos_, n);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char* ptr, std::size_t size) override {
    written_.append(ptr, size);
    return static_cast<ssize_t>(size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 40000;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 8080;
  }
  // Below FD_SETSIZE, so httplib does not refuse the request as out of descriptors.
  socket_t socket() const override { return 0; }

  bool exhausted() const { return pos_ >= size_; }
  std::string takeWritten() { return std::exchange(written_, {}); }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  std::string written_;
};

// httplib's Server with its protected per-request entry point opened to the fuzzer.
class FuzzServer : public httplib::Server {
 public:
  bool serve(httplib::Stream& stream, bool close_connection, bool& connection_closed) {
    return process_request(stream, close_connection, connection_closed, nullptr);
  }
};

FuzzServer* http = nullptr;
std::filesystem::path* folder = nullptr;

void removeFolder() {
  if (folder != nullptr) std::filesystem::remove_all(*folder);
}

// The documents of the five-link example's default guess, sampled (as http_api_test's).
server::JobDocuments realDocuments(const api::ModelCatalog& catalog) {
  const api::GaitJob job = api::parseJob(
      api::readTextFile(std::string(GAITOPT_EXAMPLES_DIR) + "/five_link_running.json"), catalog);
  const StepResult step = sampleStep(job.problem, job.start, StepSamplerOptions{});
  GaitSolverSummary summary;
  summary.termination = SolverTermination::kConverged;
  server::JobDocuments d;
  d.result_json = api::writeResultJson(job, step, summary, job.start);
  for (const api::StepFigure& f : api::stepFigures(job.problem, step, job.model.mirror, "t"))
    d.figures.emplace_back(f.file.substr(0, f.file.size() - 4), f.svg);
  return d;
}

// Status code of the first response in `written` ("HTTP/1.1 200 OK..."), or 0.
int firstStatus(const std::string& written) {
  if (written.size() < 12 || written.compare(0, 5, "HTTP/") != 0) return 0;
  return std::atoi(written.c_str() + 9);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // On tmpfs when there is one: the store syncs every transaction, and on a disk those syncs
  // would make up most of each input's time.
  const std::filesystem::path tmp = std::filesystem::is_directory("/dev/shm")
                                        ? std::filesystem::path("/dev/shm")
                                        : std::filesystem::temp_directory_path();
  std::string dir = (tmp / "gaitopt-http-fuzz-XXXXXX").string();
  check(::mkdtemp(dir.data()) != nullptr, "cannot make a temporary folder");
  folder = new std::filesystem::path(dir);
  std::atexit(removeFolder);

  // Kept for the process's life: the pool's thread uses them until exit.
  auto* catalog = new api::ModelCatalog(api::ModelCatalog::load(GAITOPT_MODELS_DIR));
  auto* store = new server::SqliteJobStore((*folder / "jobs.db").string());
  auto* metrics = new server::ServerMetrics();
  // No documents: each submitted job would otherwise add a result to the database.
  server::JobExecutor executor = [](const server::JobRecord&, const std::atomic<bool>& cancel,
                                    const server::ProgressSink&) {
    server::JobFinish f;
    f.status = cancel ? server::JobStatus::kCancelled : server::JobStatus::kSucceeded;
    f.termination = cancel ? "cancelled" : "converged";
    return f;
  };
  auto* pool = new server::SolverPool(*store, *metrics, executor, 1, server::LeaseSettings{});

  const std::string spec =
      api::readTextFile(std::string(GAITOPT_EXAMPLES_DIR) + "/five_link_running.json");
  bool inserted = false;
  server::JobRecord done;
  done.id = "jf000000000000001";
  done.spec = spec;
  done.created_at = 1.8e9;
  store->insert(done, inserted);
  store->claim("fuzz", 1.8e9 + 1.0, 1.8e9 + 11.0);
  server::JobFinish finish;
  finish.termination = "converged";
  finish.documents = realDocuments(*catalog);
  store->finish(done.id, 1, finish, 1.8e9 + 2.0);
  server::JobRecord queued;
  queued.id = "jf000000000000002";
  queued.spec = spec;
  queued.created_at = 1.8e9 + 3.0;
  store->insert(queued, inserted);

  server::HttpOptions options;
  options.max_body_bytes = 256 * 1024;
  options.auth_token = kToken;
  auto* api = new server::HttpApi(*store, 16, *pool, *metrics, *catalog, options);
  pool->start("fuzz");  // after the finished job is made: the pool claims the queued one
  http = new FuzzServer();
  api->mount(*http);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  MemoryStream stream(data, size);
  bool closed = false;
  for (int i = 0; i < kRequestsPerConnection && !closed && !stream.exhausted(); ++i) {
    const bool ok = http->serve(stream, i + 1 == kRequestsPerConnection, closed);
    const std::string written = stream.takeWritten();
    const int status = firstStatus(written);
    if (status == 500) gaitopt::fuzz::fail("HTTP 500:\n" + written.substr(0, 2000));
    if (!ok) break;
  }
  return 0;
}
