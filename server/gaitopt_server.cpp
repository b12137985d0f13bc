#include "server/gaitopt_server.hpp"

// Last: it includes <resolv.h>, whose _res macro breaks Eigen headers included after it.
#include <httplib.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>

namespace gaitopt::server {

GaitoptServer::GaitoptServer(ServerConfig config, JobExecutor executor)
    : config_(std::move(config)) {
  if (config_.workers <= 0)
    config_.workers = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  catalog_ = std::make_shared<const api::ModelCatalog>(api::ModelCatalog::load(
      config_.models_dir.empty() ? api::defaultModelsDir() : config_.models_dir));
  if (!executor) executor = makeSolverExecutor(catalog_, config_.caps);
  store_ = openStore();
  if (config_.dds) publisher_ = std::make_unique<DdsPublisher>(config_.dds_settings, metrics_);
  pool_ = std::make_unique<SolverPool>(*store_, metrics_, std::move(executor), config_.workers,
                                       config_.lease, publisher_.get());
  api_ = std::make_unique<HttpApi>(*store_, config_.queue_size, *pool_, metrics_, *catalog_,
                                   config_.http, publisher_.get());
  http_ = makeGuardedHttpServer(config_.connections, metrics_);
  // httplib listens with a backlog of 5; a deeper one keeps bursts of connections from
  // stalling about a second (../shared/ENVIRONMENT.md).
  // TCP_NODELAY (inherited by accepted sockets): httplib writes headers and body separately,
  // and Nagle's algorithm with delayed ACKs would hold each response for 40 ms.
  http_->set_socket_options([this](socket_t fd) {
    int yes = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof(yes));
    listen_fd_ = fd;
  });
  api_->mount(*http_);
}

std::unique_ptr<JobStore> GaitoptServer::openStore() const {
  if (!isPostgresConninfo(config_.db)) return std::make_unique<SqliteJobStore>(config_.db);
  // A connection for every solver thread and every HTTP thread kept idle; more HTTP threads
  // than that wait for one.
  const int connections = config_.workers + config_.connections.idle_threads;
  const auto start = std::chrono::steady_clock::now();
  double pause = 0.1;  // [s], doubling to 2 s
  for (bool told = false;; told = true) {
    try {
      return std::make_unique<PostgresJobStore>(config_.db, connections);
    } catch (const StoreError& e) {
      const double waited =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!e.unavailable()) throw;  // refused, not unreachable: waiting would not help
      if (waited + pause > config_.db_wait_seconds) {
        char buffer[64];
        std::snprintf(buffer, sizeof(buffer), " (tried for %.1f s, --db-wait)", waited);
        throw StoreError(e.what() + std::string(buffer), true);
      }
      if (!told)
        std::fprintf(stderr, "gaitoptd: waiting up to %g s for the database: %s\n",
                     config_.db_wait_seconds, e.what());
      std::this_thread::sleep_for(std::chrono::duration<double>(pause));
      pause = std::min(2.0, 2.0 * pause);
    }
  }
}

GaitoptServer::~GaitoptServer() { stop(); }

int GaitoptServer::start() {
  int port = 0;
  if (config_.port == 0) {
    port = http_->bind_to_any_port(config_.host);
  } else {
    port = http_->bind_to_port(config_.host, config_.port) ? config_.port : -1;
  }
  if (port < 0)
    throw std::runtime_error("cannot listen on " + config_.host + ":" +
                             std::to_string(config_.port) +
                             " (in use, or not this host's address)");
  if (store_->readOnly())
    std::fprintf(stderr,
                 "gaitoptd: the store %s is read-only: its jobs and results are served, "
                 "submissions and cancels get 503, nothing runs\n",
                 config_.db.c_str());
  // Two live servers cannot listen on one host and port, and a server restarted on its port
  // has its old id back: its runs left from before are then ended at once (SolverPool::start).
  server_id_ = config_.lease.server_id;
  if (server_id_.empty()) {
    char host[256] = {};
    ::gethostname(host, sizeof(host) - 1);
    server_id_ = std::string(host).append(":").append(std::to_string(port));
  }
  pool_->start(server_id_);

  if (listen_fd_ >= 0) ::listen(listen_fd_, 1024);
  listener_ = std::thread([this] { http_->listen_after_bind(); });
  while (!http_->is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return port;
}

void GaitoptServer::stop() {
  if (stopped_) return;
  stopped_ = true;
  if (http_) http_->stop();
  if (listener_.joinable()) listener_.join();
  if (pool_) pool_->shutdown(config_.finish_on_shutdown, config_.shutdown_grace_seconds);
  publisher_.reset();  // publishes what is queued, then leaves DDS
  store_.reset();      // closes the database (a WAL checkpoint)
}

}  // namespace gaitopt::server
