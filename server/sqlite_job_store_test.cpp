#include "server/sqlite_job_store.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

namespace gaitopt::server {
namespace {

// A fresh database file per test, removed afterwards (with its WAL and shared-memory files).
class SqliteJobStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::path(::testing::TempDir()) /
             (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".db"))
                .string();
    removeFiles();
  }
  void TearDown() override { removeFiles(); }
  void removeFiles() {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + suffix);
  }
  static JobRecord newJob(const std::string& id, const std::string& key = "") {
    JobRecord j;
    j.id = id;
    j.spec = R"({"gait": {"stride": 0.5}})";
    j.idempotency_key = key;
    j.created_at = 1000.0;
    return j;
  }
  std::string path_;
};

TEST_F(SqliteJobStoreTest, InsertFindAndIdempotencyKeys) {
  SqliteJobStore store(path_);
  bool inserted = false;
  const JobRecord a = store.insert(newJob("a", "key-1"), inserted);
  EXPECT_TRUE(inserted);
  EXPECT_EQ(a.status, JobStatus::kQueued);
  EXPECT_EQ(a.spec, R"({"gait": {"stride": 0.5}})");
  EXPECT_EQ(a.created_at, 1000.0);
  EXPECT_GT(a.seq, 0);
  const JobRecord again = store.insert(newJob("b", "key-1"), inserted);
  EXPECT_FALSE(inserted);
  EXPECT_EQ(again.id, "a");
  EXPECT_FALSE(store.find("b").has_value());
  EXPECT_EQ(store.findByIdempotencyKey("key-1")->id, "a");
  store.insert(newJob("c"), inserted);  // no key: never deduplicated
  store.insert(newJob("d"), inserted);
  EXPECT_TRUE(inserted);
  EXPECT_FALSE(store.findByIdempotencyKey("").has_value());
}

TEST_F(SqliteJobStoreTest, TransitionsOnlyFromTheRightStatusAndKeepAHistory) {
  SqliteJobStore store(path_);
  bool inserted = false;
  store.insert(newJob("a"), inserted);
  store.insert(newJob("b"), inserted);
  EXPECT_TRUE(store.markRunning("a", 1001.0));
  EXPECT_FALSE(store.markRunning("a", 1002.0));  // already running
  EXPECT_FALSE(store.cancelQueued("a", 1002.0));
  EXPECT_TRUE(store.cancelQueued("b", 1003.0));
  EXPECT_FALSE(store.markRunning("b", 1004.0));  // cancelled jobs never start
  store.saveProgress("a", {7, 1.5, 1.6, 0.01, 1e-8, 12.0});
  JobRecord a = *store.find("a");
  EXPECT_EQ(a.status, JobStatus::kRunning);
  EXPECT_EQ(a.attempts, 1);
  EXPECT_EQ(a.started_at, 1001.0);
  ASSERT_TRUE(a.progress.has_value());
  EXPECT_EQ(a.progress->iteration, 7);
  EXPECT_EQ(a.progress->residual, 1e-8);

  JobFinish f;
  f.status = JobStatus::kSucceeded;
  f.termination = "converged";
  f.documents = JobDocuments{"{\"x\": 1}", {{"joint_angles", "<svg/>"}, {"snapshots", "<svg2/>"}}};
  store.finish("a", f, 1010.0);
  EXPECT_THROW(store.finish("a", f, 1011.0), StoreError);  // finishes once
  a = *store.find("a");
  EXPECT_EQ(a.status, JobStatus::kSucceeded);
  EXPECT_EQ(a.finished_at, 1010.0);
  EXPECT_TRUE(a.has_result);
  EXPECT_EQ(store.result("a"), "{\"x\": 1}");
  EXPECT_EQ(store.figure("a", "snapshots"), "<svg2/>");
  EXPECT_FALSE(store.figure("a", "nope").has_value());
  EXPECT_EQ(store.figureNames("a"), (std::vector<std::string>{"joint_angles", "snapshots"}));
  EXPECT_FALSE(store.result("b").has_value());

  const auto h = store.history("a");
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(h[0].status, JobStatus::kQueued);
  EXPECT_EQ(h[1].status, JobStatus::kRunning);
  EXPECT_EQ(h[2].status, JobStatus::kSucceeded);
  EXPECT_EQ(h[2].at, 1010.0);
  EXPECT_EQ(store.find("b")->error_code, "cancelled");
}

TEST_F(SqliteJobStoreTest, ListsNewestFirstWithStatusFilterAndCursor) {
  SqliteJobStore store(path_);
  bool inserted = false;
  for (int i = 0; i < 7; ++i)
    store.insert(newJob(std::string("j").append(std::to_string(i))), inserted);
  store.markRunning("j2", 1.0);
  JobPage page = store.list(std::nullopt, std::nullopt, 3);
  ASSERT_EQ(page.jobs.size(), 3u);
  EXPECT_EQ(page.jobs[0].id, "j6");
  EXPECT_EQ(page.jobs[2].id, "j4");
  ASSERT_TRUE(page.next.has_value());
  page = store.list(std::nullopt, page.next, 3);
  EXPECT_EQ(page.jobs[0].id, "j3");
  page = store.list(std::nullopt, page.next, 3);
  ASSERT_EQ(page.jobs.size(), 1u);
  EXPECT_EQ(page.jobs[0].id, "j0");
  EXPECT_FALSE(page.next.has_value());
  page = store.list(JobStatus::kRunning, std::nullopt, 10);
  ASSERT_EQ(page.jobs.size(), 1u);
  EXPECT_EQ(page.jobs[0].id, "j2");
  EXPECT_EQ(store.list(JobStatus::kQueued, std::nullopt, 10).jobs.size(), 6u);
}

TEST_F(SqliteJobStoreTest, ReopenedStoreHasEverythingAndRecoversInterruptedRuns) {
  {
    SqliteJobStore store(path_);
    bool inserted = false;
    for (const char* id : {"done", "running", "cancelling", "queued"})
      store.insert(newJob(id), inserted);
    store.markRunning("done", 1.0);
    JobFinish f;
    f.documents = JobDocuments{"{\"r\": 2}", {}};
    store.finish("done", f, 2.0);
    store.markRunning("running", 3.0);
    store.markRunning("cancelling", 3.0);
    store.requestCancel("cancelling");
  }  // closed as a killed process would leave it: jobs marked running
  SqliteJobStore store(path_);
  const std::vector<std::string> queued = store.recover(10.0);
  EXPECT_EQ(queued, (std::vector<std::string>{"running", "queued"}));
  EXPECT_EQ(store.find("running")->status, JobStatus::kQueued);
  EXPECT_EQ(store.history("running").back().reason, "re-queued: the server stopped while it ran");
  EXPECT_EQ(store.find("cancelling")->status, JobStatus::kCancelled);
  EXPECT_EQ(store.find("done")->status, JobStatus::kSucceeded);
  EXPECT_EQ(store.result("done"), "{\"r\": 2}");
  EXPECT_TRUE(store.markRunning("running", 11.0));
  EXPECT_EQ(store.find("running")->attempts, 2);
}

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
      store.markRunning("a", 1001.0);  // waits for the lock (busy timeout 5 s)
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

TEST_F(SqliteJobStoreTest, EveryChangeOfAJobIncrementsItsVersion) {
  SqliteJobStore store(path_);
  bool inserted = false;
  store.insert(newJob("a"), inserted);
  std::int64_t last = store.find("a")->version;
  const auto changed = [&] {
    const std::int64_t now = store.find("a")->version;
    const bool grew = now > last;
    last = now;
    return grew;
  };
  ASSERT_TRUE(store.markRunning("a", 1001.0));
  EXPECT_TRUE(changed());
  store.saveProgress("a", JobProgress{1, 1.0, 2.0, 0.5, 1e-9, 0.2});
  EXPECT_TRUE(changed());
  store.requestCancel("a");
  EXPECT_TRUE(changed());
  store.requeue("a", 1002.0, "shutdown");
  EXPECT_TRUE(changed());
  ASSERT_TRUE(store.markRunning("a", 1003.0));
  EXPECT_TRUE(changed());
  JobFinish finish;
  finish.status = JobStatus::kCancelled;
  store.finish("a", finish, 1004.0);
  EXPECT_TRUE(changed());
  EXPECT_FALSE(changed());  // reads change nothing
}

// A file of the first schema (no versions recorded, no jobs.version) is migrated in place and
// keeps its jobs; a file of a newer schema than this build's is refused, not written.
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
  run("ALTER TABLE jobs DROP COLUMN version; PRAGMA user_version = 0");
  {
    SqliteJobStore store(path_);
    EXPECT_EQ(store.find("a")->version, 0);
    ASSERT_TRUE(store.markRunning("a", 1001.0));
    EXPECT_GT(store.find("a")->version, 0);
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
