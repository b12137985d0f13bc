#include "server/sqlite_job_store.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "server/store_test_support.hpp"

namespace gaitopt::server {
namespace {

using testing::newJob;

// A fresh database file per test, removed afterwards.
class SqliteJobStoreTest : public ::testing::Test {
 protected:
  testing::TestDatabaseFile file_;
  const std::string& path_ = file_.path();
};

// Reads have connections of their own: a status read answers while a write waits for the
// database's write lock (held here by a connection of another process's kind).
TEST_F(SqliteJobStoreTest, AReadDoesNotWaitForAWriteInProgress) {
  SqliteJobStore store(path_);
  bool inserted = false;
  store.insert(newJob("a"), inserted);
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  std::atomic<bool> write_done{false};
  std::thread writer([&] {
    try {
      store.claim("s", 1001.0, 1011.0);  // waits for the lock (busy timeout 5 s)
    } catch (const StoreError&) {
    }
    write_done = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the write is now waiting
  const std::optional<JobRecord> during = store.find("a");
  const bool answered_during_the_write = !write_done;
  EXPECT_EQ(sqlite3_exec(other, "COMMIT", nullptr, nullptr, nullptr), SQLITE_OK);
  writer.join();
  sqlite3_close(other);
  EXPECT_TRUE(answered_during_the_write);
  ASSERT_TRUE(during.has_value());
  EXPECT_EQ(during->status, JobStatus::kQueued);
  EXPECT_EQ(store.find("a")->status, JobStatus::kRunning);  // the committed write is seen
  EXPECT_EQ(store.history("a").size(), 2u);
}

// A file of the first schema (no versions recorded, no jobs.version, no lease) is migrated in place
// and keeps its jobs; a file of a newer schema than this build's is refused, not written.
TEST_F(SqliteJobStoreTest, MigratesAnOlderSchemaAndRefusesANewerOne) {
  {
    SqliteJobStore store(path_);
    bool inserted = false;
    store.insert(newJob("a"), inserted);
  }
  const auto run = [&](const char* sql) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    EXPECT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
    sqlite3_close(db);
  };
  run("ALTER TABLE jobs DROP COLUMN version; ALTER TABLE jobs DROP COLUMN lease_owner; "
      "ALTER TABLE jobs DROP COLUMN lease_until; PRAGMA user_version = 0");
  {
    SqliteJobStore store(path_);
    EXPECT_EQ(store.find("a")->version, 0);
    ASSERT_TRUE(store.claim("s", 1001.0, 1011.0).has_value());
    EXPECT_GT(store.find("a")->version, 0);
    EXPECT_EQ(store.find("a")->server, "s");
    EXPECT_EQ(store.renewLease("a", 1, 1020.0), std::optional<bool>(false));
  }
  run("PRAGMA user_version = 99");
  try {
    SqliteJobStore store(path_);
    ADD_FAILURE() << "a newer schema was opened";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("schema version 99"), std::string::npos) << e.what();
  }
}

TEST_F(SqliteJobStoreTest, AnUnopenableDatabaseIsAClearError) {
  try {
    SqliteJobStore store("/nonexistent-dir/x/jobs.db");
    FAIL() << "opened";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x/jobs.db"), std::string::npos);
  }
}

}  // namespace
}  // namespace gaitopt::server
