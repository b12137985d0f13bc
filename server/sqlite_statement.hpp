// Thin RAII wrappers over SQLite's C API for the store (server/sqlite_job_store): a connection
// that keeps its prepared statements, a statement with counted binds and typed column reads,
// and an immediate transaction. Every SQLite failure becomes a StoreError, so the store's
// queries need no return-code checks.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>

#include "server/sqlite_job_store.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace gaitopt::server {

// The StoreError of SQLite's result code `rc` on `db`: unavailable for the faults of the
// disk and of locking (SQLITE_FULL, IOERR, READONLY, CANTOPEN, BUSY, LOCKED, NOMEM, CORRUPT,
// NOTADB, PROTOCOL), which a later attempt may not meet.
StoreError sqliteError(sqlite3* db, int rc, const std::string& context);

// One open database handle (owned: closed on destruction) and the statements prepared on it,
// each compiled once and reused, so that a query costs its execution only. Not thread-safe:
// its user serialises the calls.
class Connection {
 public:
  explicit Connection(sqlite3* db) : db_(db) {}
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  sqlite3* handle() const { return db_; }
  // Runs SQL that returns no rows (pragmas, the schema); throws StoreError naming `context`.
  void exec(const char* sql, const std::string& context);

 private:
  friend class Statement;
  struct Prepared {
    sqlite3_stmt* stmt = nullptr;
    bool in_use = false;
  };
  sqlite3* db_;
  std::unordered_map<std::string, Prepared> prepared_;
};

// A statement of `connection`'s cache, reset and its bindings cleared on scope exit; bind()
// counts the parameters from 1. A statement whose text is already in use further up the stack
// is prepared afresh and finalised on exit.
class Statement {
 public:
  Statement(Connection& connection, const char* sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(const std::string& v);
  Statement& bind(const char* v) { return bind(std::string(v)); }
  Statement& bind(double v);
  Statement& bind(std::int64_t v);
  Statement& bind(int v) { return bind(static_cast<std::int64_t>(v)); }
  Statement& bindNull();
  // True while a row is available.
  bool step();
  std::string text(int col) const;
  double real(int col) const;
  std::int64_t integer(int col) const;
  bool isNull(int col) const;

 private:
  void check(int rc);
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  Connection::Prepared* cached_ = nullptr;  // null for a statement prepared afresh
  int n_ = 0;
};

// BEGIN IMMEDIATE ... COMMIT, rolled back unless commit() ran. Immediate, so that a write
// transaction takes the lock at its start rather than failing half-way on a busy database.
class Transaction {
 public:
  explicit Transaction(Connection& connection);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  void run(const char* sql);
  sqlite3* db_;
  bool done_ = false;
};

}  // namespace gaitopt::server
