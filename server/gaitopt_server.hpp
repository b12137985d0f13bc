// gaitoptd assembled: the store (recovered on start), the queue, the solver threads and the
// HTTP server, with an orderly stop. gaitoptd.cpp adds the command line and signals; tests run
// it in-process, with a stand-in executor where the real solver would take too long.
#pragma once

#include <memory>
#include <string>
#include <thread>

#include "api/dds/dds_settings.hpp"
#include "api/model_catalog.hpp"
#include "server/dds_publisher.hpp"
#include "server/http_api.hpp"
#include "server/http_connections.hpp"
#include "server/job_executor.hpp"
#include "server/postgres_job_store.hpp"
#include "server/server_metrics.hpp"
#include "server/solver_pool.hpp"
#include "server/sqlite_job_store.hpp"

namespace httplib {
class Server;
}

namespace gaitopt::server {

struct ServerConfig {
  std::string host = "127.0.0.1";  // loopback only unless asked
  int port = 8080;                 // 0: any free port
  std::string db = "gaitopt.db";   // SQLite file (created if missing) or PostgreSQL conninfo
  double db_wait_seconds = 30.0;   // how long to retry an unreachable PostgreSQL at start
  LeaseSettings lease;             // server_id empty: this host's name and the bound port
  int workers = 0;                 // solver threads; 0: one per core
  ConnectionLimits connections;    // HTTP threads, connection cap, timeouts
  std::size_t queue_size = 64;
  HttpOptions http;
  JobCaps caps;
  bool finish_on_shutdown = true;  // false: interrupt running jobs (re-queued) at once
  double shutdown_grace_seconds = 30.0;
  std::string models_dir;  // empty: api::defaultModelsDir()
  bool dds = true;         // publish trajectories and job events (server/dds_publisher)
  api::DdsSettings dds_settings;
};

class GaitoptServer {
 public:
  // Opens the store and the catalog; throws (StoreError, ApiError, std::runtime_error) on a
  // bad configuration. `executor` empty: the real solver.
  explicit GaitoptServer(ServerConfig config, JobExecutor executor = {});
  ~GaitoptServer();

  // Binds, ends the runs a previous life of this server left, starts the solver threads and
  // serves in a thread; returns the bound port once requests are answered. Throws when it
  // cannot bind.
  int start();
  // Stops accepting requests, then stops the solver threads as configured and closes the store.
  void stop();

  const ServerConfig& config() const { return config_; }
  // The id its leases carry (ServerConfig::lease.server_id, or the default), once started.
  const std::string& serverId() const { return server_id_; }

 private:
  ServerConfig config_;
  std::shared_ptr<const api::ModelCatalog> catalog_;
  // The store `config_.db` names; a PostgreSQL server that cannot be reached is retried with
  // backoff for db_wait_seconds, then its error is thrown, saying how long it was tried.
  std::unique_ptr<JobStore> openStore() const;

  std::unique_ptr<JobStore> store_;
  ServerMetrics metrics_;
  std::unique_ptr<DdsPublisher> publisher_;
  std::unique_ptr<SolverPool> pool_;
  std::unique_ptr<HttpApi> api_;
  std::unique_ptr<httplib::Server> http_;
  std::thread listener_;
  int listen_fd_ = -1;
  bool stopped_ = false;
  std::string server_id_;
};

}  // namespace gaitopt::server
