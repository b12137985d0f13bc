// A PostgreSQL server of the test's own (Debian's postgresql): initdb into a temporary folder,
// started by pg_ctl on a Unix socket in that folder (no TCP port), stopped and removed by the
// destructor. PostgreSQL refuses to run as root: as root, its tools run as `nobody`.
#pragma once

#include <string>

namespace gaitopt::testing {

class PostgresServer {
 public:
  // Throws std::runtime_error with the failing tool's output.
  PostgresServer();
  ~PostgresServer();
  PostgresServer(const PostgresServer&) = delete;
  PostgresServer& operator=(const PostgresServer&) = delete;

  // A libpq connection string for database `dbname` on this server.
  std::string conninfo(const std::string& dbname = "postgres") const;
  // CREATE DATABASE `name` (letters, digits and underscores), empty.
  void createDatabase(const std::string& name) const;

 private:
  // Runs a PostgreSQL tool (as nobody when root) with `args`; throws with its output on failure.
  void tool(const std::string& name, const std::string& args) const;
  std::string bindir_, dir_;
};

}  // namespace gaitopt::testing
