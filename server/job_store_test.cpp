// The JobStore contract, run unchanged against both stores: the embedded SQLite file and a
// PostgreSQL server the test starts itself (tests/support/postgres_server.hpp).
#include "server/job_store.hpp"

#include <gtest/gtest.h>
#include <libpq-fe.h>

#include <atomic>
#include <cctype>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "server/postgres_job_store.hpp"
#include "server/sqlite_job_store.hpp"
#include "server/store_test_support.hpp"
#include "tests/support/postgres_server.hpp"

namespace gaitopt::server {
namespace {

// One PostgreSQL server per test process, started by the first test that needs it.
gaitopt::testing::PostgresServer& postgres() {
  static gaitopt::testing::PostgresServer server;
  return server;
}

using testing::newJob;

class JobStoreContract : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    const std::string name =
        std::string(::testing::UnitTest::GetInstance()->current_test_info()->name());
    // A fresh database per test: an SQLite file, or a PostgreSQL database of its own.
    const std::string base = name.substr(0, name.find('/'));
    if (GetParam() == "sqlite") {
      file_ = std::make_unique<testing::TestDatabaseFile>(base);
    } else {
      std::string db;
      for (const char c : base)
        db += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      postgres().createDatabase(db);
      conninfo_ = postgres().conninfo(db);
    }
  }
  std::unique_ptr<JobStore> open() {
    if (GetParam() == "sqlite") return std::make_unique<SqliteJobStore>(file_->path());
    return std::make_unique<PostgresJobStore>(conninfo_, 4);
  }
  std::unique_ptr<testing::TestDatabaseFile> file_;
  std::string conninfo_;
};

TEST_P(JobStoreContract, InsertFindAndIdempotencyKeys) {
  const auto store = open();
  bool inserted = false;
  const JobRecord a = store->insert(newJob("a", "key-1"), inserted);
  EXPECT_TRUE(inserted);
  EXPECT_EQ(a.status, JobStatus::kQueued);
  EXPECT_EQ(a.spec, R"({"gait": {"stride": 0.5}})");
  EXPECT_EQ(a.created_at, 1000.0);
  EXPECT_GT(a.seq, 0);
  const JobRecord again = store->insert(newJob("b", "key-1"), inserted);
  EXPECT_FALSE(inserted);
  EXPECT_EQ(again.id, "a");
  EXPECT_FALSE(store->find("b").has_value());
  EXPECT_EQ(store->findByIdempotencyKey("key-1")->id, "a");
  store->insert(newJob("c"), inserted);  // no key: never deduplicated
  store->insert(newJob("d"), inserted);
  EXPECT_TRUE(inserted);
  EXPECT_FALSE(store->findByIdempotencyKey("").has_value());
}

TEST_P(JobStoreContract, TransitionsOnlyFromTheRightStatusAndKeepAHistory) {
  const auto store = open();
  bool inserted = false;
  store->insert(newJob("a"), inserted);
  store->insert(newJob("b"), inserted);
  EXPECT_TRUE(store->markRunning("a", 1001.0));
  EXPECT_FALSE(store->markRunning("a", 1002.0));  // already running
  EXPECT_FALSE(store->cancelQueued("a", 1002.0));
  EXPECT_TRUE(store->cancelQueued("b", 1003.0));
  EXPECT_FALSE(store->markRunning("b", 1004.0));  // cancelled jobs never start
  store->saveProgress("a", {7, 1.5, 1.6, 0.01, 1e-8, 12.0});
  JobRecord a = *store->find("a");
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
  store->finish("a", f, 1010.0);
  EXPECT_THROW(store->finish("a", f, 1011.0), StoreError);  // finishes once
  a = *store->find("a");
  EXPECT_EQ(a.status, JobStatus::kSucceeded);
  EXPECT_EQ(a.finished_at, 1010.0);
  EXPECT_TRUE(a.has_result);
  EXPECT_EQ(store->result("a"), "{\"x\": 1}");
  EXPECT_EQ(store->figure("a", "snapshots"), "<svg2/>");
  EXPECT_FALSE(store->figure("a", "nope").has_value());
  EXPECT_EQ(store->figureNames("a"), (std::vector<std::string>{"joint_angles", "snapshots"}));
  EXPECT_FALSE(store->result("b").has_value());

  const auto h = store->history("a");
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(h[0].status, JobStatus::kQueued);
  EXPECT_EQ(h[1].status, JobStatus::kRunning);
  EXPECT_EQ(h[2].status, JobStatus::kSucceeded);
  EXPECT_EQ(h[2].at, 1010.0);
  EXPECT_EQ(store->find("b")->error_code, "cancelled");
}

TEST_P(JobStoreContract, ListsNewestFirstWithStatusFilterAndCursor) {
  const auto store = open();
  bool inserted = false;
  for (int i = 0; i < 7; ++i)
    store->insert(newJob(std::string("j").append(std::to_string(i))), inserted);
  store->markRunning("j2", 1.0);
  JobPage page = store->list(std::nullopt, std::nullopt, 3);
  ASSERT_EQ(page.jobs.size(), 3u);
  EXPECT_EQ(page.jobs[0].id, "j6");
  EXPECT_EQ(page.jobs[2].id, "j4");
  ASSERT_TRUE(page.next.has_value());
  page = store->list(std::nullopt, page.next, 3);
  EXPECT_EQ(page.jobs[0].id, "j3");
  page = store->list(std::nullopt, page.next, 3);
  ASSERT_EQ(page.jobs.size(), 1u);
  EXPECT_EQ(page.jobs[0].id, "j0");
  EXPECT_FALSE(page.next.has_value());
  page = store->list(JobStatus::kRunning, std::nullopt, 10);
  ASSERT_EQ(page.jobs.size(), 1u);
  EXPECT_EQ(page.jobs[0].id, "j2");
  EXPECT_EQ(store->list(JobStatus::kQueued, std::nullopt, 10).jobs.size(), 6u);
}

TEST_P(JobStoreContract, ReopenedStoreHasEverythingAndRecoversInterruptedRuns) {
  {
    const auto store = open();
    bool inserted = false;
    for (const char* id : {"done", "running", "cancelling", "queued"})
      store->insert(newJob(id), inserted);
    store->markRunning("done", 1.0);
    JobFinish f;
    f.documents = JobDocuments{"{\"r\": 2}", {}};
    store->finish("done", f, 2.0);
    store->markRunning("running", 3.0);
    store->markRunning("cancelling", 3.0);
    store->requestCancel("cancelling");
  }  // closed as a killed process would leave it: jobs marked running
  const auto store = open();
  const std::vector<std::string> queued = store->recover(10.0);
  EXPECT_EQ(queued, (std::vector<std::string>{"running", "queued"}));
  EXPECT_EQ(store->find("running")->status, JobStatus::kQueued);
  EXPECT_EQ(store->history("running").back().reason, "re-queued: the server stopped while it ran");
  EXPECT_EQ(store->find("cancelling")->status, JobStatus::kCancelled);
  EXPECT_EQ(store->find("done")->status, JobStatus::kSucceeded);
  EXPECT_EQ(store->result("done"), "{\"r\": 2}");
  EXPECT_TRUE(store->markRunning("running", 11.0));
  EXPECT_EQ(store->find("running")->attempts, 2);
}

TEST_P(JobStoreContract, EveryChangeOfAJobIncrementsItsVersion) {
  const auto store = open();
  bool inserted = false;
  store->insert(newJob("a"), inserted);
  std::int64_t last = store->find("a")->version;
  const auto changed = [&] {
    const std::int64_t now = store->find("a")->version;
    const bool grew = now > last;
    last = now;
    return grew;
  };
  ASSERT_TRUE(store->markRunning("a", 1001.0));
  EXPECT_TRUE(changed());
  store->saveProgress("a", JobProgress{1, 1.0, 2.0, 0.5, 1e-9, 0.2});
  EXPECT_TRUE(changed());
  store->requestCancel("a");
  EXPECT_TRUE(changed());
  store->requeue("a", 1002.0, "shutdown");
  EXPECT_TRUE(changed());
  ASSERT_TRUE(store->markRunning("a", 1003.0));
  EXPECT_TRUE(changed());
  JobFinish finish;
  finish.status = JobStatus::kCancelled;
  store->finish("a", finish, 1004.0);
  EXPECT_TRUE(changed());
  EXPECT_FALSE(changed());  // reads change nothing
}

// The unique index decides: of simultaneous submissions with one key exactly one is inserted,
// and every one of them gets its job back.
TEST_P(JobStoreContract, SimultaneousSubmissionsWithOneKeyMakeOneJob) {
  const auto store = open();
  constexpr int kThreads = 8;
  std::atomic<int> inserted_count{0};
  std::vector<std::string> ids(kThreads);
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&, i] {
      bool inserted = false;
      ids[i] =
          store->insert(newJob(std::string("j").append(std::to_string(i)), "the-key"), inserted).id;
      if (inserted) ++inserted_count;
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(inserted_count, 1);
  for (const std::string& id : ids) EXPECT_EQ(id, ids[0]);
  EXPECT_EQ(store->list(std::nullopt, std::nullopt, 100).jobs.size(), 1u);
  EXPECT_EQ(store->history(ids[0]).size(), 1u);
}

class PostgresJobStoreTest : public JobStoreContract {};

// One server per database until the queue is shared: a second store is refused, saying why.
TEST_P(PostgresJobStoreTest, ASecondStoreOnOneDatabaseIsRefused) {
  const auto first = open();
  try {
    const auto second = open();
    ADD_FAILURE() << "a second store opened";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("another gaitoptd"), std::string::npos) << e.what();
    EXPECT_FALSE(e.unavailable());
  }
  bool inserted = false;
  first->insert(newJob("a"), inserted);  // the first goes on
  EXPECT_TRUE(inserted);
}

TEST_P(PostgresJobStoreTest, AnUnreachableServerIsUnavailableAndANewerSchemaRefused) {
  try {
    PostgresJobStore store("host=/nonexistent-dir port=1 user=postgres dbname=x connect_timeout=2",
                           1);
    ADD_FAILURE() << "connected";
  } catch (const StoreError& e) {
    EXPECT_TRUE(e.unavailable());
    EXPECT_NE(std::string(e.what()).find("cannot connect to PostgreSQL"), std::string::npos)
        << e.what();
  }
  { const auto store = open(); }  // migrated
  PGconn* conn = PQconnectdb(conninfo_.c_str());
  ASSERT_EQ(PQstatus(conn), CONNECTION_OK);
  PQclear(PQexec(conn, "INSERT INTO schema_migrations (version) VALUES (99)"));
  PQfinish(conn);
  try {
    const auto store = open();
    ADD_FAILURE() << "a newer schema was opened";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("schema version 99"), std::string::npos) << e.what();
  }
}

TEST(PostgresConninfo, UrisAndKeywordStringsArePostgresqlAndPathsSqlite) {
  EXPECT_TRUE(isPostgresConninfo("postgresql://gaitopt@db.example:5432/jobs"));
  EXPECT_TRUE(isPostgresConninfo("postgres:///jobs"));
  EXPECT_TRUE(isPostgresConninfo("host=/run/postgresql dbname=gaitopt"));
  EXPECT_FALSE(isPostgresConninfo("./gaitopt.db"));
  EXPECT_FALSE(isPostgresConninfo("/data/a=b.db"));
  EXPECT_FALSE(isPostgresConninfo("jobs.db"));
}

INSTANTIATE_TEST_SUITE_P(Stores, JobStoreContract, ::testing::Values("sqlite", "postgresql"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });
INSTANTIATE_TEST_SUITE_P(Stores, PostgresJobStoreTest, ::testing::Values("postgresql"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

}  // namespace
}  // namespace gaitopt::server
