#include "server/sqlite_statement.hpp"

#include <sqlite3.h>

namespace gaitopt::server {

Statement::Statement(sqlite3* db, const char* sql) : db_(db) {
  if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK)
    throw StoreError(std::string("store: cannot prepare statement: ") + sqlite3_errmsg(db));
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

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
  throw StoreError(std::string("store: ") + sqlite3_errmsg(db_));
}

std::string Statement::text(int col) const {
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
  return p == nullptr ? std::string() : std::string(p, sqlite3_column_bytes(stmt_, col));
}

double Statement::real(int col) const { return sqlite3_column_double(stmt_, col); }

std::int64_t Statement::integer(int col) const { return sqlite3_column_int64(stmt_, col); }

bool Statement::isNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }

void Statement::check(int rc) {
  if (rc != SQLITE_OK) throw StoreError(std::string("store: bind: ") + sqlite3_errmsg(db_));
}

Transaction::Transaction(sqlite3* db) : db_(db) { run("BEGIN IMMEDIATE"); }

Transaction::~Transaction() {
  if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  run("COMMIT");
  done_ = true;
}

void Transaction::run(const char* sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error != nullptr ? error : "unknown error";
    sqlite3_free(error);
    throw StoreError(std::string("store: ") + sql + ": " + message);
  }
}

}  // namespace gaitopt::server
