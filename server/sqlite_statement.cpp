#include "server/sqlite_statement.hpp"

#include <sqlite3.h>

namespace gaitopt::server {

StoreError sqliteError(sqlite3* db, int rc, const std::string& context) {
  bool unavailable = false;
  switch (rc & 0xff) {  // the primary code of an extended one
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_READONLY:
    case SQLITE_CANTOPEN:
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_NOMEM:
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
    case SQLITE_PROTOCOL:
      unavailable = true;
      break;
    default:
      break;
  }
  const char* message = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  return StoreError("store: " + context + ": " + message, unavailable);
}

Connection::~Connection() {
  for (auto& entry : prepared_) sqlite3_finalize(entry.second.stmt);
  sqlite3_close(db_);
}

void Connection::exec(const char* sql, const std::string& context) {
  const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) throw sqliteError(db_, rc, context);
}

Statement::Statement(Connection& connection, const char* sql) : db_(connection.db_) {
  Connection::Prepared& entry = connection.prepared_[sql];
  if (entry.stmt != nullptr && !entry.in_use) {
    stmt_ = entry.stmt;
  } else {
    const int rc = sqlite3_prepare_v3(db_, sql, -1, SQLITE_PREPARE_PERSISTENT, &stmt_, nullptr);
    if (rc != SQLITE_OK) throw sqliteError(db_, rc, "cannot prepare statement");
    if (entry.stmt == nullptr) entry.stmt = stmt_;
  }
  if (entry.stmt == stmt_) {
    cached_ = &entry;
    entry.in_use = true;
  }
}

Statement::~Statement() {
  if (cached_ == nullptr) {
    sqlite3_finalize(stmt_);
    return;
  }
  // Ends the statement's read of the database (its error, if any, was thrown by step()).
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  cached_->in_use = false;
}

Statement& Statement::bind(const std::string& v) {
  check(sqlite3_bind_text(stmt_, ++n_, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  return *this;
}

Statement& Statement::bind(double v) {
  check(sqlite3_bind_double(stmt_, ++n_, v));
  return *this;
}

Statement& Statement::bind(std::int64_t v) {
  check(sqlite3_bind_int64(stmt_, ++n_, v));
  return *this;
}

Statement& Statement::bindNull() {
  check(sqlite3_bind_null(stmt_, ++n_));
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  throw sqliteError(db_, rc, "step");
}

std::string Statement::text(int col) const {
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
  return p == nullptr ? std::string() : std::string(p, sqlite3_column_bytes(stmt_, col));
}

double Statement::real(int col) const { return sqlite3_column_double(stmt_, col); }

std::int64_t Statement::integer(int col) const { return sqlite3_column_int64(stmt_, col); }

bool Statement::isNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }

void Statement::check(int rc) {
  if (rc != SQLITE_OK) throw sqliteError(db_, rc, "bind");
}

Transaction::Transaction(Connection& connection) : db_(connection.handle()) {
  run("BEGIN IMMEDIATE");
}

Transaction::~Transaction() {
  if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  run("COMMIT");
  done_ = true;
}

void Transaction::run(const char* sql) {
  const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) throw sqliteError(db_, rc, sql);
}

}  // namespace gaitopt::server
