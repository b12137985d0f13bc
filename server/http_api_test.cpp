// gaitoptd's HTTP API in-process, on a free loopback port, with a stand-in solver the test
// controls (it reports progress, then waits until released or cancelled). Its documents are
// those of a real step: the default initial guess of the five-link job sampled and written by
// api/, so the CSV and figure routes serve real output. The real solver runs in the
// process-level tests (tests/gaitoptd_*).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "api/gait_job.hpp"
#include "api/result_json.hpp"
#include "api/step_figures.hpp"
#include "core/result/step_sampler.hpp"
#include "server/gaitopt_server.hpp"

// Last: it includes <resolv.h>, whose _res macro breaks Eigen headers included after it.
#include <httplib.h>

namespace gaitopt::server {
namespace {

using nlohmann::json;

const std::string kJob = R"({"model": {"bundled": "five_link_runner"},
                             "gait": {"stride": 0.5, "period": 0.5}})";

// The documents of a real (unsolved) step.
const JobDocuments& realDocuments() {
  static const JobDocuments docs = [] {
    const auto catalog = api::ModelCatalog::load(GAITOPT_MODELS_DIR);
    const api::GaitJob job = api::parseJob(kJob, catalog);
    const GaitProblem& problem = job.problem;
    const GaitSolution& guess = job.start;
    const StepResult step = sampleStep(problem, guess, StepSamplerOptions{});
    GaitSolverSummary summary;
    summary.termination = SolverTermination::kConverged;
    JobDocuments d;
    d.result_json = api::writeResultJson(job, step, summary, guess);
    for (const api::StepFigure& f : api::stepFigures(problem, step, job.model.mirror, "t"))
      d.figures.emplace_back(f.file.substr(0, f.file.size() - 4), f.svg);
    return d;
  }();
  return docs;
}

class StandInSolver {
 public:
  JobFinish run(const std::atomic<bool>& cancel, const ProgressSink& progress) {
    progress({3, 1.25, 1.5, 0.125, 1e-8, 0.5});
    std::unique_lock<std::mutex> lock(mutex_);
    ++started_;
    started_cv_.notify_all();
    // Polls the cancel flag as the real solver does.
    while (!released_ && !cancel) released_cv_.wait_for(lock, std::chrono::milliseconds(10));
    JobFinish f;
    if (cancel) {
      f.status = JobStatus::kCancelled;
      f.error_code = "cancelled";
      f.termination = "cancelled";
      return f;
    }
    f.status = JobStatus::kSucceeded;
    f.termination = "converged";
    f.documents = realDocuments();
    return f;
  }
  void release() {
    std::lock_guard<std::mutex> lock(mutex_);
    released_ = true;
    released_cv_.notify_all();
  }
  void waitStarted(int n) {
    std::unique_lock<std::mutex> lock(mutex_);
    started_cv_.wait_for(lock, std::chrono::seconds(30), [&] { return started_ >= n; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable released_cv_, started_cv_;
  bool released_ = false;
  int started_ = 0;
};

class HttpApiTest : public ::testing::Test {
 protected:
  void start(int workers = 2, std::size_t queue_size = 16, const std::string& token = "") {
    db_ = (std::filesystem::path(::testing::TempDir()) /
           (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".db"))
              .string();
    removeDb();
    ServerConfig config;
    config.port = 0;
    config.db = db_;
    config.workers = workers;
    config.queue_size = queue_size;
    config.http.max_body_bytes = 64 * 1024;
    config.http.auth_token = token;
    config.finish_on_shutdown = false;
    config.models_dir = GAITOPT_MODELS_DIR;
    config.dds = false;  // DDS has its own tests (tests/dds)
    server_ = std::make_unique<GaitoptServer>(
        config, [this](const JobRecord&, const std::atomic<bool>& cancel,
                       const ProgressSink& progress) { return solver_.run(cancel, progress); });
    port_ = server_->start();
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
    client_->set_read_timeout(std::chrono::seconds(10));
  }
  void TearDown() override {
    solver_.release();
    if (server_) server_->stop();
    removeDb();
  }
  void removeDb() {
    for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(db_ + s);
  }
  httplib::Result post(const std::string& body, httplib::Headers headers = {}) {
    return client_->Post("/v1/jobs", headers, body, "application/json");
  }
  static json body(const httplib::Result& r) { return json::parse(r->body); }
  std::string submit() {
    auto r = post(kJob);
    EXPECT_EQ(r->status, 202) << r->body;
    return body(r)["id"];
  }
  json waitForStatus(const std::string& id, const std::string& status) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    json j;
    while (std::chrono::steady_clock::now() < deadline) {
      j = body(client_->Get("/v1/jobs/" + id));
      if (j["status"] == status) return j;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ADD_FAILURE() << "job " << id << " never became " << status << ": " << j.dump();
    return j;
  }
  static void expectError(const httplib::Result& r, int status, const std::string& code,
                          const std::string& field = "") {
    ASSERT_TRUE(r) << "no response";
    EXPECT_EQ(r->status, status) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
    const json e = json::parse(r->body).at("error");
    EXPECT_EQ(e.at("code"), code) << r->body;
    EXPECT_EQ(e.at("field"), field) << r->body;
    EXPECT_FALSE(e.at("message").get<std::string>().empty());
  }

  StandInSolver solver_;
  std::unique_ptr<GaitoptServer> server_;
  std::unique_ptr<httplib::Client> client_;
  std::string db_;
  int port_ = 0;
};

TEST_F(HttpApiTest, SubmitAnswers202WithLocationAndTheQueuedJob) {
  start(/*workers=*/1);
  solver_.release();
  auto r = post(kJob);
  ASSERT_EQ(r->status, 202) << r->body;
  const json job = body(r);
  const std::string id = job["id"];
  EXPECT_EQ(r->get_header_value("Location"), "/v1/jobs/" + id);
  EXPECT_EQ(job["status"], "queued");
  EXPECT_EQ(job["links"]["self"], "/v1/jobs/" + id);
  EXPECT_TRUE(job["created_at"].get<std::string>().ends_with("Z"));
  const json done = waitForStatus(id, "succeeded");
  EXPECT_EQ(done["attempts"], 1);
  EXPECT_EQ(done["termination"], "converged");
  ASSERT_EQ(done["history"].size(), 3u);
  EXPECT_EQ(done["history"][1]["status"], "running");
  EXPECT_EQ(done["links"]["result"], "/v1/jobs/" + id + "/result");
  EXPECT_EQ(done["links"]["plots"].size(), 7u);
}

TEST_F(HttpApiTest, BadJobsAre400NamingTheField) {
  start();
  expectError(post(R"({"model": {"bundled": "five_link_runner"},
                        "gait": {"stride": -0.5, "period": 0.5}})"),
              400, "invalid_job", "gait.stride");
  expectError(post(R"({"model": {"bundled": "five_link_runner"},
                        "gait": {"stride": 0.5, "period": 0.5}, "solver": {"nodes": 1}})"),
              400, "invalid_job", "solver.nodes");
  expectError(post(R"({"model": {"bundled": "nope"}, "gait": {"stride": 0.5, "period": 0.5}})"),
              400, "unknown_model", "model.bundled");
  expectError(post("{not json"), 400, "invalid_json");
  // Nothing was stored for them.
  EXPECT_EQ(body(client_->Get("/v1/jobs"))["jobs"].size(), 0u);
}

TEST_F(HttpApiTest, ProtocolErrorsHaveTheOneErrorShape) {
  start();
  expectError(client_->Post("/v1/jobs", kJob, "text/plain"), 415, "unsupported_media_type");
  expectError(post(std::string(100 * 1024, ' ')), 413, "body_too_large");
  expectError(client_->Get("/v1/nothing"), 404, "not_found");
  expectError(client_->Get("/v1/jobs/j0000000000000000"), 404, "not_found");
  expectError(client_->Get("/v1/jobs/j0000000000000000/result"), 404, "not_found");
  const auto r = client_->Put("/v1/jobs", kJob, "application/json");
  expectError(r, 405, "method_not_allowed");
  EXPECT_EQ(r->get_header_value("Allow"), "GET, POST");
  expectError(client_->Post("/v1/models", "{}", "application/json"), 405, "method_not_allowed");
  expectError(client_->Get("/v1/jobs?status=done"), 400, "invalid_query", "status");
  expectError(client_->Get("/v1/jobs?limit=0"), 400, "invalid_query", "limit");
  expectError(client_->Get("/v1/jobs?cursor=abc"), 400, "invalid_query", "cursor");
  expectError(client_->Get("/v1/jobs?colour=red"), 400, "invalid_query", "colour");
}

TEST_F(HttpApiTest, IdempotencyKeyReturnsTheSameJobAnd409ForADifferentBody) {
  start();
  const httplib::Headers key = {{"Idempotency-Key", "retry-me"}};
  auto first = post(kJob, key);
  ASSERT_EQ(first->status, 202);
  // The same job again, spelled differently: the same JSON value.
  auto again = post(R"({"gait": {"period": 0.5, "stride": 0.5},
                        "model": {"bundled": "five_link_runner"}})",
                    key);
  ASSERT_EQ(again->status, 202) << again->body;
  EXPECT_EQ(body(again)["id"], body(first)["id"]);
  EXPECT_EQ(again->get_header_value("Idempotent-Replayed"), "true");
  expectError(post(R"({"model": {"bundled": "five_link_runner"},
                       "gait": {"stride": 0.6, "period": 0.5}})",
                   key),
              409, "idempotency_key_reused", "Idempotency-Key");
  EXPECT_EQ(body(client_->Get("/v1/jobs"))["jobs"].size(), 1u);
}

TEST_F(HttpApiTest, AFullQueueAnswers503AndStatusStaysFastWhileSolversAreBusy) {
  start(/*workers=*/1, /*queue_size=*/1);
  const std::string running = submit();
  solver_.waitStarted(1);
  const std::string queued = submit();
  const auto r = post(kJob);
  expectError(r, 503, "queue_full");
  EXPECT_FALSE(r->get_header_value("Retry-After").empty());
  // The only solver thread is busy: status is still answered, with the live progress.
  const json j = waitForStatus(running, "running");
  EXPECT_EQ(j["progress"]["iteration"], 3);
  EXPECT_EQ(j["progress"]["energy_J"], 1.25);
  EXPECT_EQ(j["progress"]["continuity_residual"], 1e-8);
  EXPECT_GE(j["progress"]["elapsed_seconds"].get<double>(), 0.0);
  EXPECT_EQ(body(client_->Get("/v1/jobs/" + queued))["status"], "queued");
  expectError(client_->Get("/v1/jobs/" + running + "/result"), 409, "not_finished");
}

TEST_F(HttpApiTest, CancelQueuedAtOnceAndRunningWithinASecond) {
  start(/*workers=*/1);
  const std::string running = submit();
  solver_.waitStarted(1);
  const std::string queued = submit();
  auto r = client_->Delete("/v1/jobs/" + queued);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(body(r)["status"], "cancelled");
  r = client_->Delete("/v1/jobs/" + running);
  ASSERT_EQ(r->status, 202) << r->body;
  EXPECT_EQ(body(r)["cancel_requested"], true);
  const auto t0 = std::chrono::steady_clock::now();
  const json j = waitForStatus(running, "cancelled");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
  EXPECT_EQ(j["error"]["code"], "cancelled");
  expectError(client_->Delete("/v1/jobs/" + running), 409, "already_finished");
  expectError(client_->Get("/v1/jobs/" + running + "/result"), 404, "no_result");
}

TEST_F(HttpApiTest, ResultAsJsonCsvAndFigures) {
  start();
  solver_.release();
  const std::string id = submit();
  waitForStatus(id, "succeeded");
  auto r = client_->Get("/v1/jobs/" + id + "/result");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
  EXPECT_EQ(r->body, realDocuments().result_json);  // byte for byte what the solver produced
  r = client_->Get("/v1/jobs/" + id + "/result?format=csv");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "text/csv; charset=utf-8");
  const std::size_t rows = std::count(r->body.begin(), r->body.end(), '\n');
  EXPECT_EQ(rows, 1 + json::parse(realDocuments().result_json)["trajectory"]["t"].size());
  expectError(client_->Get("/v1/jobs/" + id + "/result?format=xml"), 400, "invalid_query",
              "format");
  r = client_->Get("/v1/jobs/" + id + "/plots/joint_angles.svg");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/svg+xml");
  EXPECT_EQ(r->body.rfind("<svg", 0), 0u);
  expectError(client_->Get("/v1/jobs/" + id + "/plots/nothing.svg"), 404, "not_found");
}

TEST_F(HttpApiTest, ListIsNewestFirstWithCursorAndStatusFilter) {
  start(/*workers=*/1);
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(submit());
  solver_.waitStarted(1);
  json page = body(client_->Get("/v1/jobs?limit=2"));
  ASSERT_EQ(page["jobs"].size(), 2u);
  EXPECT_EQ(page["jobs"][0]["id"], ids[4]);
  EXPECT_EQ(page["jobs"][1]["id"], ids[3]);
  std::vector<std::string> seen;
  std::string cursor = page["next_cursor"];
  for (;;) {
    page = body(client_->Get("/v1/jobs?limit=2&cursor=" + cursor));
    for (const auto& j : page["jobs"]) seen.push_back(j["id"]);
    if (page["next_cursor"].is_null()) break;
    cursor = page["next_cursor"];
  }
  EXPECT_EQ(seen, (std::vector<std::string>{ids[2], ids[1], ids[0]}));
  page = body(client_->Get("/v1/jobs?status=running"));
  ASSERT_EQ(page["jobs"].size(), 1u);
  EXPECT_EQ(page["jobs"][0]["id"], ids[0]);
  EXPECT_EQ(body(client_->Get("/v1/jobs?status=queued"))["jobs"].size(), 4u);
}

TEST_F(HttpApiTest, ModelsHealthMetricsAndTheOpenApiDocument) {
  start();
  json models = body(client_->Get("/v1/models"));
  ASSERT_GE(models["models"].size(), 1u);
  const json m = body(client_->Get("/v1/models/five_link_runner"));
  EXPECT_EQ(m["name"], "five_link_runner");
  EXPECT_EQ(m["coordinates"].size(), 7u);
  EXPECT_EQ(m["actuated"].size(), 4u);
  EXPECT_EQ(m["mirror"].size(), 2u);
  EXPECT_NEAR(m["mass_kg"].get<double>(), 60.0, 1e-9);
  expectError(client_->Get("/v1/models/nope"), 404, "not_found", "name");
  EXPECT_EQ(body(client_->Get("/healthz"))["status"], "ok");
  const auto doc = client_->Get("/v1/openapi.yaml");
  ASSERT_EQ(doc->status, 200);
  EXPECT_NE(doc->body.find("openapi: 3.1.0"), std::string::npos);

  solver_.release();
  waitForStatus(submit(), "succeeded");
  // The counters follow the store's commit: wait for them rather than race them.
  std::string text;
  for (int i = 0; i < 1000; ++i) {
    text = client_->Get("/metrics")->body;
    if (text.find("gaitopt_solve_seconds_count 1\n") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_NE(text.find("gaitopt_jobs_finished_total{status=\"succeeded\"} 1\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("gaitopt_solve_seconds_count 1\n"), std::string::npos);
  EXPECT_NE(text.find("gaitopt_queue_depth 0\n"), std::string::npos);
  EXPECT_NE(text.find("gaitopt_http_requests_total{code=\"202\"} 1\n"), std::string::npos);
  EXPECT_NE(text.find("gaitopt_http_requests_total{code=\"404\"} 1\n"), std::string::npos);
}

TEST_F(HttpApiTest, BearerTokenGuardsEverythingButHealth) {
  start(2, 16, "s3cret-token");
  EXPECT_EQ(client_->Get("/healthz")->status, 200);
  auto r = client_->Get("/v1/jobs");
  expectError(r, 401, "unauthorized");
  EXPECT_EQ(r->get_header_value("WWW-Authenticate"), "Bearer realm=\"gaitoptd\"");
  expectError(client_->Get("/v1/jobs", {{"Authorization", "Bearer s3cret-tokeX"}}), 401,
              "unauthorized");
  expectError(client_->Get("/metrics"), 401, "unauthorized");
  client_->set_bearer_token_auth("s3cret-token");
  EXPECT_EQ(client_->Get("/v1/jobs")->status, 200);
  EXPECT_EQ(post(kJob)->status, 202);
}

// A burst of simultaneous submissions (more than httplib's default listen backlog of 5): all
// accepted, each once, none lost.
TEST_F(HttpApiTest, ABurstOfSimultaneousSubmissionsIsAcceptedWhole) {
  start(/*workers=*/1, /*queue_size=*/64);
  constexpr int kClients = 32;
  std::vector<std::string> ids(kClients);
  std::vector<int> codes(kClients, 0);
  std::vector<std::thread> threads;
  for (int i = 0; i < kClients; ++i) {
    threads.emplace_back([&, i] {
      httplib::Client c("127.0.0.1", port_);
      c.set_read_timeout(std::chrono::seconds(30));
      const auto r = c.Post("/v1/jobs", kJob, "application/json");
      if (!r) return;
      codes[i] = r->status;
      ids[i] = json::parse(r->body).value("id", "");
    });
  }
  for (std::thread& t : threads) t.join();
  for (int i = 0; i < kClients; ++i) EXPECT_EQ(codes[i], 202) << i;
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(std::unique(ids.begin(), ids.end()), ids.end());
  EXPECT_EQ(body(client_->Get("/v1/jobs?limit=100"))["jobs"].size(), std::size_t{kClients});
}

}  // namespace
}  // namespace gaitopt::server
