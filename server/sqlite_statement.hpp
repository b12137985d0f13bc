// Thin RAII wrappers over SQLite's C API for the store (server/sqlite_job_store): a prepared
// statement with counted binds and typed column reads, and an immediate transaction. Every
// SQLite failure becomes a StoreError, so the store's queries need no return-code checks.
#pragma once

#include <cstdint>
#include <string>

#include "server/sqlite_job_store.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace gaitopt::server {

// The StoreError of SQLite's result code `rc` on `db`: unavailable for the faults of the
// disk and of locking (SQLITE_FULL, IOERR, READONLY, CANTOPEN, BUSY, LOCKED, NOMEM, CORRUPT,
// NOTADB, PROTOCOL), which a later attempt may not meet.
StoreError sqliteError(sqlite3* db, int rc, const std::string& context);

// A prepared statement, finalised on scope exit; bind() counts the parameters from 1.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql);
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
  int n_ = 0;
};

// BEGIN IMMEDIATE ... COMMIT, rolled back unless commit() ran. Immediate, so that a write
// transaction takes the lock at its start rather than failing half-way on a busy database.
class Transaction {
 public:
  explicit Transaction(sqlite3* db);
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
