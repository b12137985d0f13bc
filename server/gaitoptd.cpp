// gaitoptd: the gait optimisation job service. See server/http_api.hpp for the routes and
// `gaitoptd --help` for the flags; each flag has a GAITOPT_* environment variable.
// Prints "gaitoptd listening on http://HOST:PORT" on stdout once it answers requests.
// DDS: loopback only unless FASTRTPS_DEFAULT_PROFILES_FILE names a Fast DDS profiles file
// (api/dds/dds_settings.hpp).
// SIGTERM / SIGINT: stop accepting, finish (or interrupt and re-queue) the running jobs, close
// the store, exit 0.
#include <pthread.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <exception>
#include <string>

#include "api/api_error.hpp"
#include "api/model_catalog.hpp"
#include "api/token_file.hpp"
#include "server/gaitopt_server.hpp"

namespace {

// Every open connection is a descriptor: the soft limit (often 1024) must leave room for the
// connection cap plus the store, DDS and the listening socket, up to the hard limit.
void raiseOpenFileLimit(int max_connections) {
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0) return;
  const rlim_t wanted = static_cast<rlim_t>(max_connections) + 256;
  if (limit.rlim_cur >= wanted) return;
  limit.rlim_cur = limit.rlim_max == RLIM_INFINITY ? wanted : std::min(wanted, limit.rlim_max);
  if (setrlimit(RLIMIT_NOFILE, &limit) != 0 || limit.rlim_cur < wanted)
    std::fprintf(stderr, "gaitoptd: warning: %llu open files allowed, fewer than %llu\n",
                 static_cast<unsigned long long>(limit.rlim_cur),
                 static_cast<unsigned long long>(wanted));
}

}  // namespace

int main(int argc, char** argv) {
  using gaitopt::server::ServerConfig;
  ServerConfig config;
  std::string token_file, shutdown = "finish";
  config.models_dir = gaitopt::api::defaultModelsDir();

  CLI::App app{"gaitoptd: minimum-energy gait optimisation jobs over HTTP/JSON (see README)"};
  app.add_option("--host", config.host, "address to listen on")
      ->envname("GAITOPT_HOST")
      ->capture_default_str();
  app.add_option("--port", config.port, "TCP port; 0 picks a free one")
      ->envname("GAITOPT_PORT")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  app.add_option("--db", config.db,
                 "where jobs and results are kept: an SQLite file (created if missing), or a "
                 "PostgreSQL database as a postgresql:// URI or libpq keyword string")
      ->envname("GAITOPT_DB")
      ->capture_default_str();
  app.add_option("--db-wait", config.db_wait_seconds,
                 "how long to retry a PostgreSQL database that cannot be reached at start [s]")
      ->envname("GAITOPT_DB_WAIT")
      ->check(CLI::Range(0.0, 86400.0))
      ->capture_default_str();
  app.add_option("--server-id", config.lease.server_id,
                 "this server's name in the leases of the jobs it runs, unique among the servers "
                 "on one database; default: the host's name and the port")
      ->envname("GAITOPT_SERVER_ID");
  app.add_option("--lease", config.lease.lease_seconds,
                 "a running job's lease, renewed by its server; a job whose lease ran out "
                 "(its server died) is run again by any server [s]")
      ->envname("GAITOPT_LEASE")
      ->check(CLI::Range(0.5, 3600.0))
      ->capture_default_str();
  app.add_option("--max-attempts", config.lease.max_attempts,
                 "runs of a job that end without their server (a crash, an expired lease) "
                 "before the job fails")
      ->envname("GAITOPT_MAX_ATTEMPTS")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--workers", config.workers, "solver threads; 0: one per core")
      ->envname("GAITOPT_WORKERS")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();
  gaitopt::server::ConnectionLimits& connections = config.connections;
  app.add_option("--http-threads", connections.idle_threads,
                 "HTTP threads kept when idle; more start, one per open connection")
      ->envname("GAITOPT_HTTP_THREADS")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("--max-connections", connections.max_connections,
                 "HTTP connections open at once; beyond it new ones get 503")
      ->envname("GAITOPT_MAX_CONNECTIONS")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--idle-timeout", connections.idle_timeout_seconds,
                 "a connection without a request in progress is closed after this [s]")
      ->envname("GAITOPT_IDLE_TIMEOUT")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  app.add_option("--request-timeout", connections.request_timeout_seconds,
                 "a request (line, headers, body) must arrive within this of its first byte, "
                 "or gets 408 [s]")
      ->envname("GAITOPT_REQUEST_TIMEOUT")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  app.add_option("--write-timeout", connections.write_timeout_seconds,
                 "a client that does not take its answer for this long is dropped [s]")
      ->envname("GAITOPT_WRITE_TIMEOUT")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  app.add_option("--keep-alive-requests", connections.max_requests_per_connection,
                 "requests served on one connection before it is closed")
      ->envname("GAITOPT_KEEP_ALIVE_REQUESTS")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--queue-size", config.queue_size, "queued jobs before submissions get 503")
      ->envname("GAITOPT_QUEUE_SIZE")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--max-body", config.http.max_body_bytes,
                 "largest request body [bytes]; larger ones get 413")
      ->envname("GAITOPT_MAX_BODY")
      ->check(CLI::Range(1024, 1 << 30))
      ->capture_default_str();
  app.add_option("--max-iterations", config.caps.max_iterations,
                 "cap on a job's solver.max_iterations")
      ->envname("GAITOPT_MAX_ITERATIONS")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--max-time", config.caps.max_time_seconds,
                 "cap on a job's solver.max_time_seconds [s]")
      ->envname("GAITOPT_MAX_TIME")
      ->check(CLI::Range(1.0, 1e6))
      ->capture_default_str();
  app.add_option("--auth-token-file", token_file,
                 "file whose first line is the bearer token every route but /healthz requires")
      ->envname("GAITOPT_AUTH_TOKEN_FILE");
  app.add_option("--shutdown", shutdown,
                 "on SIGTERM/SIGINT: 'finish' the running jobs (up to --shutdown-grace), or "
                 "'cancel' them at once; interrupted jobs are re-queued for the next start")
      ->envname("GAITOPT_SHUTDOWN")
      ->check(CLI::IsMember({"finish", "cancel"}))
      ->capture_default_str();
  app.add_option("--shutdown-grace", config.shutdown_grace_seconds,
                 "longest wait for running jobs at shutdown [s]")
      ->envname("GAITOPT_SHUTDOWN_GRACE")
      ->check(CLI::Range(0.0, 86400.0))
      ->capture_default_str();
  app.add_option("--models-dir", config.models_dir, "folder of catalog.json and the URDFs")
      ->envname("GAITOPT_MODELS_DIR")
      ->capture_default_str();
  bool no_dds = false;
  app.add_flag("--no-dds", no_dds, "do not publish on DDS")->envname("GAITOPT_NO_DDS");
  app.add_option("--dds-domain", config.dds_settings.domain_id, "DDS domain id")
      ->envname("GAITOPT_DDS_DOMAIN")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--dds-topic-prefix", config.dds_settings.topic_prefix,
                 "topics PREFIX/trajectory, PREFIX/job_events and rt/PREFIX/joint_trajectory")
      ->envname("GAITOPT_DDS_TOPIC_PREFIX")
      ->capture_default_str();
  app.add_option("--dds-depth", config.dds_settings.depth,
                 "trajectories kept for late-joining subscribers (KEEP_LAST depth)")
      ->envname("GAITOPT_DDS_DEPTH")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  config.dds = !no_dds;
  config.finish_on_shutdown = shutdown == "finish";

  // The signals are taken by sigwait below, not by handlers: every thread started from here on
  // inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
  raiseOpenFileLimit(connections.max_connections);

  try {
    if (!token_file.empty()) config.http.auth_token = gaitopt::api::readTokenFile(token_file);
    gaitopt::server::GaitoptServer server(config);
    const int port = server.start();
    std::fprintf(stderr, "gaitoptd: server id %s\n", server.serverId().c_str());
    std::printf("gaitoptd listening on http://%s:%d\n", config.host.c_str(), port);
    std::fflush(stdout);
    int signal = 0;
    sigwait(&signals, &signal);
    std::fprintf(stderr, "gaitoptd: %s: stopping (%s running jobs)\n",
                 signal == SIGTERM ? "SIGTERM" : "SIGINT",
                 config.finish_on_shutdown ? "finishing" : "re-queueing");
    server.stop();
    std::fprintf(stderr, "gaitoptd: stopped\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gaitoptd: %s\n", e.what());
    return 1;
  }
  return 0;
}
