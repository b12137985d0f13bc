#include "server/postgres_connection.hpp"

#include <libpq-fe.h>
#include <poll.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace gaitopt::server {

PgParam::PgParam(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", v);
  text = buffer;
}

PgResult::~PgResult() { PQclear(result_); }

int PgResult::rows() const { return PQntuples(result_); }

long PgResult::affected() const { return std::strtol(PQcmdTuples(result_), nullptr, 10); }

std::string PgResult::text(int col) const {
  return std::string(PQgetvalue(result_, row_, col), PQgetlength(result_, row_, col));
}

double PgResult::real(int col) const {
  return std::strtod(PQgetvalue(result_, row_, col), nullptr);
}

std::int64_t PgResult::integer(int col) const {
  return std::strtoll(PQgetvalue(result_, row_, col), nullptr, 10);
}

bool PgResult::isNull(int col) const { return PQgetisnull(result_, row_, col) == 1; }

PgConnection::PgConnection(const std::string& conninfo) : conninfo_(conninfo) { reconnect(); }

PgConnection::~PgConnection() { PQfinish(conn_); }

void PgConnection::reconnect() {
  PQfinish(conn_);
  prepared_.clear();
  conn_ = PQconnectdb(conninfo_.c_str());
  if (PQstatus(conn_) != CONNECTION_OK) {
    std::string message = conn_ != nullptr ? PQerrorMessage(conn_) : "out of memory";
    while (!message.empty() && message.back() == '\n') message.pop_back();
    // libpq made a connection object to carry the error: freed here, since a constructor that
    // throws runs no destructor (every failed attempt of a waiting start would leak one).
    PQfinish(conn_);
    conn_ = nullptr;
    throw StoreError("store: cannot connect to PostgreSQL: " + message, true);
  }
  // The schema's CREATE ... IF NOT EXISTS would print a notice to stderr at every start.
  PQclear(PQexec(conn_, "SET client_min_messages = warning"));
}

bool PgConnection::healthy() const { return PQstatus(conn_) == CONNECTION_OK; }

bool PgConnection::alive() {
  if (!healthy()) return false;
  // An idle connection is sent nothing, unless the server is ending it (a FATAL message, then
  // the socket's end): anything to read means it is gone.
  pollfd p{PQsocket(conn_), POLLIN, 0};
  return ::poll(&p, 1, 0) == 0;
}

std::vector<PgNotification> PgConnection::awaitNotifications(double timeout, int wake_fd) {
  pollfd p[2] = {{PQsocket(conn_), POLLIN, 0}, {wake_fd, POLLIN, 0}};
  if (::poll(p, 2, static_cast<int>(timeout * 1000.0)) < 0 && errno != EINTR)
    throw StoreError("store: poll: " + std::string(std::strerror(errno)), true);
  if ((p[0].revents & (POLLIN | POLLHUP | POLLERR)) != 0 && PQconsumeInput(conn_) == 0)
    throw failure("waiting for notifications", nullptr);
  std::vector<PgNotification> out;
  while (PGnotify* n = PQnotifies(conn_)) {
    out.push_back({n->relname, n->extra});
    PQfreemem(n);
  }
  return out;
}

StoreError PgConnection::failure(const std::string& context, pg_result* result) const {
  std::string message = PQerrorMessage(conn_);
  while (!message.empty() && message.back() == '\n') message.pop_back();
  const char* state = result != nullptr ? PQresultErrorField(result, PG_DIAG_SQLSTATE) : nullptr;
  // Unavailable: the connection is gone (class 08 or no SQLSTATE from a lost server), the
  // server shuts down or restarts (57P), is out of resources (53) or in recovery (57P03).
  const bool unavailable = !healthy() || state == nullptr || std::strncmp(state, "08", 2) == 0 ||
                           std::strncmp(state, "57P", 3) == 0 || std::strncmp(state, "53", 2) == 0;
  PQclear(result);
  return StoreError("store: " + context + ": " + message, unavailable);
}

PgResult PgConnection::exec(const char* sql, std::initializer_list<PgParam> params) {
  auto it = prepared_.find(sql);
  if (it == prepared_.end()) {
    std::string name = "s";
    name += std::to_string(prepared_.size());
    PGresult* r = PQprepare(conn_, name.c_str(), sql, static_cast<int>(params.size()), nullptr);
    if (PQresultStatus(r) != PGRES_COMMAND_OK) throw failure("cannot prepare statement", r);
    PQclear(r);
    it = prepared_.emplace(sql, name).first;
  }
  const char* values[16];
  if (params.size() > 16) throw StoreError("store: more than 16 parameters in " + std::string(sql));
  int n = 0;
  for (const PgParam& p : params) values[n++] = p.text ? p.text->c_str() : nullptr;
  PGresult* r = PQexecPrepared(conn_, it->second.c_str(), n, values, nullptr, nullptr, 0);
  const ExecStatusType status = PQresultStatus(r);
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) throw failure("query", r);
  return PgResult(r);
}

void PgConnection::command(const char* sql) {
  PGresult* r = PQexec(conn_, sql);
  const ExecStatusType status = PQresultStatus(r);
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) throw failure(sql, r);
  PQclear(r);
}

PgTransaction::PgTransaction(PgConnection& connection) : connection_(connection) {
  connection_.command("BEGIN");
}

PgTransaction::~PgTransaction() {
  if (done_ || !connection_.healthy()) return;
  try {
    connection_.command("ROLLBACK");
  } catch (const StoreError&) {
    // The connection is reconnected when it is next taken from the pool.
  }
}

void PgTransaction::commit() {
  connection_.command("COMMIT");
  done_ = true;
}

PgPool::PgPool(const std::string& conninfo, int size) {
  for (int i = 0; i < size; ++i) {
    connections_.push_back(std::make_unique<PgConnection>(conninfo));
    free_.push_back(connections_.back().get());
  }
}

PgPool::Lease PgPool::acquire() {
  std::unique_lock<std::mutex> lock(mutex_);
  available_.wait(lock, [&] { return !free_.empty(); });
  PgConnection* connection = free_.back();
  free_.pop_back();
  lock.unlock();
  Lease lease(*this, connection);
  if (!connection->alive()) connection->reconnect();  // throws: the lease returns it
  return lease;
}

PgPool::Lease::~Lease() {
  if (connection_ != nullptr) pool_->release(connection_);
}

void PgPool::release(PgConnection* connection) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(connection);
  }
  available_.notify_one();
}

}  // namespace gaitopt::server
