// Thin RAII wrappers over libpq for the PostgreSQL store (server/postgres_job_store): a
// connection that prepares each statement once, its results, a transaction and a small pool.
// Every failure becomes a StoreError, unavailable when the server cannot be reached (a later
// attempt may succeed), so the store's queries need no return-code checks.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "server/job_store.hpp"

struct pg_conn;
struct pg_result;

namespace gaitopt::server {

// One text parameter of a query; empty for SQL NULL.
struct PgParam {
  PgParam(std::nullptr_t) {}                            // NOLINT: NULL reads as such at the call
  PgParam(const std::string& v) : text(v) {}            // NOLINT
  PgParam(const char* v) : text(std::string(v)) {}      // NOLINT
  PgParam(double v);                                    // NOLINT: round-trip precision
  PgParam(std::int64_t v) : text(std::to_string(v)) {}  // NOLINT
  PgParam(int v) : text(std::to_string(v)) {}           // NOLINT
  std::optional<std::string> text;
};

// A query's result, cleared on scope exit; the reads have the names of the SQLite statement's
// (server/sqlite_statement.hpp), so one row mapping serves both stores.
class PgResult {
 public:
  explicit PgResult(pg_result* result) : result_(result) {}
  ~PgResult();
  PgResult(PgResult&& other) noexcept : result_(other.result_), row_(other.row_) {
    other.result_ = nullptr;
  }
  PgResult(const PgResult&) = delete;
  PgResult& operator=(const PgResult&) = delete;
  PgResult& operator=(PgResult&&) = delete;

  int rows() const;
  // The rows changed by an INSERT, UPDATE or DELETE.
  long affected() const;
  // Selects row r for the column reads below (row 0 at first).
  const PgResult& row(int r) {
    row_ = r;
    return *this;
  }
  std::string text(int col) const;
  double real(int col) const;
  std::int64_t integer(int col) const;
  bool isNull(int col) const;

 private:
  pg_result* result_;
  int row_ = 0;
};

// A NOTIFY received: its channel and payload.
struct PgNotification {
  std::string channel, payload;
};

class PgConnection {
 public:
  // Connects with a libpq connection string or URI; throws StoreError (unavailable).
  explicit PgConnection(const std::string& conninfo);
  ~PgConnection();
  PgConnection(const PgConnection&) = delete;
  PgConnection& operator=(const PgConnection&) = delete;

  // Runs `sql` with $1, $2, ... bound to `params` (text), prepared on this connection at its
  // first use and reused after.
  PgResult exec(const char* sql, std::initializer_list<PgParam> params = {});
  // Runs SQL without parameters or preparation (BEGIN, COMMIT, the schema).
  void command(const char* sql);
  // False after the server closed or lost the connection.
  bool healthy() const;
  // healthy(), and nothing arrived while the connection was idle: a server that shut down or
  // restarted has sent its end, which shows here without a round trip.
  bool alive();
  // Waits up to `timeout` [s] for notifications of the channels this session LISTENs to, or
  // for `wake_fd` to become readable; returns those that arrived (none after a timeout or a
  // wake). Throws StoreError (unavailable) when the connection is lost.
  std::vector<PgNotification> awaitNotifications(double timeout, int wake_fd);
  // Reconnects (the prepared statements are gone with the old session); throws StoreError.
  void reconnect();

 private:
  StoreError failure(const std::string& context, pg_result* result) const;
  pg_conn* conn_ = nullptr;
  std::string conninfo_;
  std::unordered_map<std::string, std::string> prepared_;  // SQL -> statement name
};

// BEGIN ... COMMIT, rolled back unless commit() ran.
class PgTransaction {
 public:
  explicit PgTransaction(PgConnection& connection);
  ~PgTransaction();
  PgTransaction(const PgTransaction&) = delete;
  PgTransaction& operator=(const PgTransaction&) = delete;
  void commit();

 private:
  PgConnection& connection_;
  bool done_ = false;
};

// `size` connections, each used by one thread at a time. A connection the server dropped is
// reconnected when it is next taken.
class PgPool {
 public:
  PgPool(const std::string& conninfo, int size);

  class Lease {
   public:
    Lease(PgPool& pool, PgConnection* connection) : pool_(&pool), connection_(connection) {}
    ~Lease();
    Lease(Lease&& other) noexcept : pool_(other.pool_), connection_(other.connection_) {
      other.connection_ = nullptr;
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Lease& operator=(Lease&&) = delete;
    PgConnection& operator*() const { return *connection_; }
    PgConnection* operator->() const { return connection_; }

   private:
    PgPool* pool_;
    PgConnection* connection_;
  };

  // Waits for a free connection; throws StoreError (unavailable) when it cannot reconnect one.
  Lease acquire();

 private:
  void release(PgConnection* connection);
  std::vector<std::unique_ptr<PgConnection>> connections_;
  std::vector<PgConnection*> free_;
  std::mutex mutex_;
  std::condition_variable available_;
};

}  // namespace gaitopt::server
