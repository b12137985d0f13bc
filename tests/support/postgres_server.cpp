#include "tests/support/postgres_server.hpp"

#include <libpq-fe.h>
#include <pwd.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace gaitopt::testing {
namespace {

constexpr int kPort = 5432;  // names the socket file in the server's own folder only

// Runs `command` with its output (stdout and stderr) into `out`; its exit status.
int run(const std::string& command, std::string& out) {
  std::array<char, 256> buffer{};
  out.clear();
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) out += buffer.data();
  return ::pclose(pipe);
}

}  // namespace

PostgresServer::PostgresServer() {
  if (run("pg_config --bindir", bindir_) == 0) {
    while (!bindir_.empty() && bindir_.back() == '\n') bindir_.pop_back();
  } else {
    bindir_.clear();
  }
  if (bindir_.empty() || !std::filesystem::exists(bindir_ + "/initdb"))
    bindir_ = "/usr/lib/postgresql/15/bin";  // Debian's postgresql-15
  if (!std::filesystem::exists(bindir_ + "/initdb"))
    throw std::runtime_error("PostgreSQL's initdb not found (install Debian's postgresql)");
  char pattern[] = "/tmp/gaitopt-pg-XXXXXX";
  if (::mkdtemp(pattern) == nullptr) throw std::runtime_error("mkdtemp failed");
  dir_ = pattern;
  if (::geteuid() == 0) {
    const passwd* nobody = ::getpwnam("nobody");
    if (nobody == nullptr || ::chown(dir_.c_str(), nobody->pw_uid, nobody->pw_gid) != 0)
      throw std::runtime_error("cannot hand " + dir_ + " to nobody");
  }
  tool("initdb", "-D " + dir_ + "/data -U postgres --auth=trust -E UTF8 --no-locale -N");
  tool("pg_ctl", "-D " + dir_ + "/data -l " + dir_ + "/log -w -o \"-k " + dir_ +
                     " -c listen_addresses='' -p " + std::to_string(kPort) + "\" start");
}

PostgresServer::~PostgresServer() {
  try {
    tool("pg_ctl", "-D " + dir_ + "/data -m fast -w stop");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "PostgresServer: %s\n", e.what());
  }
  std::error_code ignored;
  std::filesystem::remove_all(dir_, ignored);
}

void PostgresServer::tool(const std::string& name, const std::string& args) const {
  const std::string as = ::geteuid() == 0 ? "runuser -u nobody -- " : "";
  const std::string command = as + bindir_ + "/" + name + " " + args;
  std::string out;
  if (run(command, out) != 0) {
    std::ifstream log(dir_ + "/log");
    std::stringstream server_log;
    server_log << log.rdbuf();
    throw std::runtime_error(command + " failed:\n" + out + server_log.str());
  }
}

std::string PostgresServer::conninfo(const std::string& dbname) const {
  return "host=" + dir_ + " port=" + std::to_string(kPort) + " user=postgres dbname=" + dbname;
}

void PostgresServer::createDatabase(const std::string& name) const {
  PGconn* conn = PQconnectdb(conninfo().c_str());
  std::string error;
  if (PQstatus(conn) != CONNECTION_OK) {
    error = PQerrorMessage(conn);
  } else {
    PGresult* r = PQexec(conn, ("CREATE DATABASE " + name).c_str());
    if (PQresultStatus(r) != PGRES_COMMAND_OK) error = PQerrorMessage(conn);
    PQclear(r);
  }
  PQfinish(conn);
  if (!error.empty()) throw std::runtime_error("CREATE DATABASE " + name + ": " + error);
}

}  // namespace gaitopt::testing
