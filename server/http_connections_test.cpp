// gaitoptd's connection layer in-process: idle and trickling clients do not starve the
// service, requests that do not arrive in time are 408, connections beyond the cap are 503,
// and once the clients are gone the server's threads and descriptors are back where they were.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "server/gaitopt_server.hpp"

// Last: it includes <resolv.h>, whose _res macro breaks Eigen headers included after it.
#include <httplib.h>

namespace gaitopt::server {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

const std::string kJob = R"({"model": {"bundled": "five_link_runner"},
                             "gait": {"stride": 0.5, "period": 0.5}})";

std::size_t entriesIn(const char* dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}
std::size_t openDescriptors() { return entriesIn("/proc/self/fd"); }
std::size_t threads() { return entriesIn("/proc/self/task"); }

// A raw TCP connection to the server; closed when destroyed.
class RawConnection {
 public:
  explicit RawConnection(int port) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = fd_ >= 0 && ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0;
  }
  ~RawConnection() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  bool connected() const { return connected_; }
  bool send(const std::string& bytes) {
    return ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL) ==
           static_cast<ssize_t>(bytes.size());
  }
  // Everything the server sends until it closes, or until `timeout` passes.
  std::string receiveUntilClosed(std::chrono::milliseconds timeout) {
    timeval tv{static_cast<time_t>(timeout.count() / 1000),
               static_cast<suseconds_t>(timeout.count() % 1000 * 1000)};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    std::string out;
    char buf[4096];
    for (;;) {
      const ssize_t n = ::recv(fd_, buf, sizeof(buf), 0);
      if (n <= 0) {
        closed_by_server_ = n == 0;
        return out;
      }
      out.append(buf, static_cast<std::size_t>(n));
    }
  }
  // One whole answer (headers and the Content-Length bytes of its body), or what came of it
  // before `timeout`.
  std::string receiveAnswer(std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    std::string out;
    char buf[4096];
    while (std::chrono::steady_clock::now() < until) {
      const std::size_t head = out.find("\r\n\r\n");
      if (head != std::string::npos) {
        const std::size_t at = out.find("Content-Length: ");
        const std::size_t length = at < head ? std::stoul(out.substr(at + 16)) : 0;
        if (out.size() >= head + 4 + length) return out;
      }
      const ssize_t n = ::recv(fd_, buf, sizeof(buf), MSG_DONTWAIT);
      if (n == 0) break;
      if (n > 0)
        out.append(buf, static_cast<std::size_t>(n));
      else
        std::this_thread::sleep_for(1ms);
    }
    return out;
  }
  bool closedByServer() const { return closed_by_server_; }

 private:
  int fd_;
  bool connected_ = false;
  bool closed_by_server_ = false;
};

const std::string kSlowPostHead =
    "POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
    "Content-Length: 100000\r\n\r\n";

class HttpConnectionsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // The clients' and the server's ends of every connection are in this one process.
    rlimit limit{};
    ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &limit), 0);
    limit.rlim_cur = limit.rlim_max;
    ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &limit), 0);
    ASSERT_GE(limit.rlim_cur, 2000u) << "this test needs 2000 open files";
  }

  void start(const ConnectionLimits& limits) {
    db_ = (std::filesystem::path(::testing::TempDir()) /
           (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".db"))
              .string();
    removeDb();
    ServerConfig config;
    config.port = 0;
    config.db = db_;
    config.workers = 1;
    config.connections = limits;
    config.models_dir = GAITOPT_MODELS_DIR;
    config.dds = false;
    config.finish_on_shutdown = false;
    // A solver that fails at once: these tests are about the connections, not the jobs.
    server_ = std::make_unique<GaitoptServer>(
        config, [](const JobRecord&, const std::atomic<bool>&, const ProgressSink&) {
          JobFinish f;
          f.status = JobStatus::kFailed;
          f.error_code = "stand_in";
          f.error_message = "no solver in this test";
          return f;
        });
    port_ = server_->start();
  }
  void TearDown() override {
    if (server_) server_->stop();
    removeDb();
  }
  void removeDb() {
    for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(db_ + s);
  }
  // A new client that gives up after `timeout`, as an impatient user would.
  httplib::Client client(std::chrono::milliseconds timeout) const {
    httplib::Client c("127.0.0.1", port_);
    c.set_connection_timeout(timeout);
    c.set_read_timeout(timeout);
    c.set_write_timeout(timeout);
    return c;
  }
  long metric(const std::string& name) const {
    auto r = client(5s).Get("/metrics");
    return r ? metricIn(r->body, name) : -1;
  }
  static long metricIn(const std::string& body, const std::string& name) {
    const std::size_t at = body.find("\n" + name + " ");
    return at == std::string::npos ? -1 : std::stol(body.substr(at + name.size() + 2));
  }
  // The server at rest: no connection open but the scraping one, the idle threads only, and
  // the descriptor count steady. Returns that count (0 if it never settles), taken while the
  // scraping connection is open: it is kept alive through the polls, so that no connection's
  // server end is still closing when the descriptors are counted.
  std::size_t settled(const ConnectionLimits& limits) const {
    httplib::Client scrape = client(5s);
    scrape.set_keep_alive(true);
    std::size_t last = 0, same = 0;
    const bool steady = eventually(
        [&] {
          const auto r = scrape.Get("/metrics");
          if (!r || metricIn(r->body, "gaitopt_http_connections_open") != 1 ||
              metricIn(r->body, "gaitopt_http_threads") != limits.idle_threads)
            return same = 0, false;
          const std::size_t fds = openDescriptors();
          same = fds == last ? same + 1 : 0;
          last = fds;
          return same >= 5;
        },
        30s);
    return steady ? last : 0;
  }
  // Waits until `done` holds; false if it still does not after `timeout`.
  template <class Predicate>
  static bool eventually(Predicate done, std::chrono::seconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (!done()) {
      if (std::chrono::steady_clock::now() > until) return false;
      std::this_thread::sleep_for(50ms);
    }
    return true;
  }

  std::unique_ptr<GaitoptServer> server_;
  std::string db_;
  int port_ = 0;
};

TEST_F(HttpConnectionsTest, IdleAndTricklingClientsDoNotStarveHealthOrSubmissions) {
  ConnectionLimits limits;
  limits.idle_timeout_seconds = 60;  // the idle clients stay open for the whole test
  limits.request_timeout_seconds = 60;
  start(limits);
  ASSERT_EQ(client(5s).Get("/healthz")->status, 200);  // the store and catalog are open
  const std::size_t fds_before = settled(limits);
  ASSERT_GT(fds_before, 0u);
  const std::size_t threads_before = threads();

  std::vector<std::unique_ptr<RawConnection>> idle, slow;
  for (int i = 0; i < 500; ++i) {
    idle.push_back(std::make_unique<RawConnection>(port_));
    ASSERT_TRUE(idle.back()->connected());
  }
  for (int i = 0; i < 50; ++i) {
    slow.push_back(std::make_unique<RawConnection>(port_));
    ASSERT_TRUE(slow.back()->connected());
    ASSERT_TRUE(slow.back()->send(kSlowPostHead + "{"));
  }
  // The slow clients go on sending a byte of their bodies every 100 ms.
  std::atomic<bool> trickling{true};
  std::thread trickle([&] {
    while (trickling) {
      for (auto& c : slow) c->send(" ");
      std::this_thread::sleep_for(100ms);
    }
  });
  // Every one of them is held by the server (the /metrics request itself is the 551st).
  EXPECT_TRUE(eventually([&] { return metric("gaitopt_http_connections_open") == 551; }, 20s))
      << metric("gaitopt_http_connections_open");

  // A new client that waits at most a second is answered.
  auto health = client(1s).Get("/healthz");
  ASSERT_TRUE(health) << httplib::to_string(health.error());
  EXPECT_EQ(health->status, 200);
  auto submitted = client(1s).Post("/v1/jobs", kJob, "application/json");
  ASSERT_TRUE(submitted) << httplib::to_string(submitted.error());
  EXPECT_EQ(submitted->status, 202) << submitted->body;

  EXPECT_GE(metric("gaitopt_http_threads"), 551);

  trickling = false;
  trickle.join();
  idle.clear();
  slow.clear();
  // Once they are gone, the server's ends close and its extra threads end.
  EXPECT_EQ(settled(limits), fds_before);
  EXPECT_EQ(threads(), threads_before);
}

TEST_F(HttpConnectionsTest, ARequestNotThereInTimeIs408AndAnIdleConnectionIsClosed) {
  ConnectionLimits limits;
  limits.idle_timeout_seconds = 0.3;
  limits.request_timeout_seconds = 0.5;
  start(limits);

  RawConnection slow(port_);
  ASSERT_TRUE(slow.send(kSlowPostHead + "{\"model\""));
  const std::string answer = slow.receiveUntilClosed(10s);
  EXPECT_TRUE(slow.closedByServer());
  ASSERT_EQ(answer.rfind("HTTP/1.1 408 ", 0), 0u) << answer;
  const json error = json::parse(answer.substr(answer.find("\r\n\r\n") + 4)).at("error");
  EXPECT_EQ(error.at("code"), "request_timeout");

  // Headers that never end are cut the same way.
  RawConnection endless(port_);
  ASSERT_TRUE(endless.send("GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: "));
  EXPECT_EQ(endless.receiveUntilClosed(10s).rfind("HTTP/1.1 408 ", 0), 0u);

  RawConnection idle(port_);
  EXPECT_EQ(idle.receiveUntilClosed(10s), "");
  EXPECT_TRUE(idle.closedByServer());
  EXPECT_EQ(metric("gaitopt_http_request_timeouts_total"), 2);

  // A connection that keeps sending whole requests in time is served throughout.
  RawConnection alive(port_);
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(alive.send("GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n"));
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_TRUE(alive.send("GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n"));
  const std::string answers = alive.receiveUntilClosed(10s);
  std::size_t ok = 0;
  for (std::size_t at = answers.find("HTTP/1.1 200 "); at != std::string::npos;
       at = answers.find("HTTP/1.1 200 ", at + 1))
    ++ok;
  EXPECT_EQ(ok, 4u) << answers;
}

TEST_F(HttpConnectionsTest, ConnectionsBeyondTheCapAre503AndTheServerRecovers) {
  ConnectionLimits limits;
  limits.max_connections = 4;
  limits.idle_timeout_seconds = 60;
  start(limits);

  // Four connections, each answered once and then held open (keep-alive): the cap is reached.
  std::vector<std::unique_ptr<RawConnection>> held;
  for (int i = 0; i < 4; ++i) {
    held.push_back(std::make_unique<RawConnection>(port_));
    ASSERT_TRUE(held.back()->send("GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n"));
    ASSERT_EQ(held.back()->receiveAnswer(5s).rfind("HTTP/1.1 200 ", 0), 0u);
  }

  auto refused = client(5s).Get("/healthz");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 503);
  EXPECT_EQ(refused->get_header_value("Retry-After"), "1");
  EXPECT_EQ(json::parse(refused->body).at("error").at("code"), "too_many_connections");

  // Until the server has seen the held connections close, a new one is still refused (and
  // counted).
  held.clear();
  int refused_again = 0;
  EXPECT_TRUE(eventually(
      [&] {
        auto r = client(5s).Get("/healthz");
        if (r && r->status == 503) ++refused_again;
        return r && r->status == 200;
      },
      10s));
  EXPECT_EQ(metric("gaitopt_http_connections_refused_total"), 1 + refused_again);
}

}  // namespace
}  // namespace gaitopt::server
