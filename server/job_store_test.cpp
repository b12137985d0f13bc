// The JobStore contract, run unchanged against both stores: the embedded SQLite file and a
// PostgreSQL server the test starts itself (tests/support/postgres_server.hpp).
#include "server/job_store.hpp"

#include <gtest/gtest.h>
#include <libpq-fe.h>

#include <algorithm>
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

// A claim as server "s1" at `at`, with a lease of 10 s.
std::optional<JobRecord> claim(JobStore& store, double at, const std::string& owner = "s1") {
  return store.claim(owner, at, at + 10.0);
}

TEST_P(JobStoreContract, TransitionsOnlyFromTheRightStatusAndKeepAHistory) {
  const auto store = open();
  bool inserted = false;
  store->insert(newJob("a"), inserted);
  store->insert(newJob("b"), inserted);
  EXPECT_FALSE(store->cancelQueued("c", 1002.0));  // no such job
  EXPECT_EQ(claim(*store, 1001.0)->id, "a");       // the oldest first
  EXPECT_FALSE(store->cancelQueued("a", 1002.0));
  EXPECT_TRUE(store->cancelQueued("b", 1003.0));
  EXPECT_FALSE(claim(*store, 1004.0).has_value());  // cancelled jobs never start
  store->saveProgress("a", 1, {7, 1.5, 1.6, 0.01, 1e-8, 12.0});
  JobRecord a = *store->find("a");
  EXPECT_EQ(a.status, JobStatus::kRunning);
  EXPECT_EQ(a.attempts, 1);
  EXPECT_EQ(a.started_at, 1001.0);
  EXPECT_EQ(a.server, "s1");
  ASSERT_TRUE(a.progress.has_value());
  EXPECT_EQ(a.progress->iteration, 7);
  EXPECT_EQ(a.progress->residual, 1e-8);

  JobFinish f;
  f.status = JobStatus::kSucceeded;
  f.termination = "converged";
  f.documents = JobDocuments{"{\"x\": 1}", {{"joint_angles", "<svg/>"}, {"snapshots", "<svg2/>"}}};
  EXPECT_TRUE(store->finish("a", 1, f, 1010.0));
  EXPECT_FALSE(store->finish("a", 1, f, 1011.0));  // finishes once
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
  EXPECT_EQ(store->queuedCount(), 0);
}

TEST_P(JobStoreContract, ListsNewestFirstWithStatusFilterAndCursor) {
  const auto store = open();
  bool inserted = false;
  for (int i = 0; i < 7; ++i)
    store->insert(newJob(std::string("j").append(std::to_string(i))), inserted);
  EXPECT_EQ(store->queuedCount(), 7);
  EXPECT_EQ(claim(*store, 1.0)->id, "j0");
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
  EXPECT_EQ(page.jobs[0].id, "j0");
  EXPECT_EQ(store->list(JobStatus::kQueued, std::nullopt, 10).jobs.size(), 6u);
  EXPECT_EQ(store->queuedCount(), 6);
}

TEST_P(JobStoreContract, ReopenedStoreHasEverythingAndRecoversInterruptedRuns) {
  {
    const auto store = open();
    bool inserted = false;
    for (const char* id : {"done", "running", "cancelling", "queued"})
      store->insert(newJob(id), inserted);
    ASSERT_EQ(claim(*store, 1.0)->id, "done");
    JobFinish f;
    f.documents = JobDocuments{"{\"r\": 2}", {}};
    store->finish("done", 1, f, 2.0);
    ASSERT_EQ(claim(*store, 3.0)->id, "running");
    ASSERT_EQ(claim(*store, 3.0)->id, "cancelling");
    store->requestCancel("cancelling");
  }  // closed as a killed process would leave it: jobs marked running
  const auto store = open();
  EXPECT_EQ(store->recover("s1", 10.0, 3), (std::vector<std::string>{"running", "cancelling"}));
  EXPECT_EQ(store->find("running")->status, JobStatus::kQueued);
  EXPECT_EQ(store->history("running").back().reason, "re-queued: the server stopped while it ran");
  EXPECT_EQ(store->find("cancelling")->status, JobStatus::kCancelled);
  EXPECT_EQ(store->find("cancelling")->error_code, "cancelled");
  EXPECT_EQ(store->find("done")->status, JobStatus::kSucceeded);
  EXPECT_EQ(store->result("done"), "{\"r\": 2}");
  const std::optional<JobRecord> rerun = claim(*store, 11.0);
  ASSERT_TRUE(rerun.has_value());
  EXPECT_EQ(rerun->id, "running");
  EXPECT_EQ(rerun->attempts, 2);
  EXPECT_EQ(claim(*store, 11.0)->id, "queued");
}

// A run holds its job by its lease: renewed, it keeps it; left to expire, the job ends its run
// (queued again, or failed after max_attempts runs) and the old run's writes change nothing.
TEST_P(JobStoreContract, AnExpiredLeaseEndsTheRunAndTheOldRunWritesNothing) {
  const auto store = open();
  bool inserted = false;
  store->insert(newJob("a"), inserted);
  ASSERT_TRUE(claim(*store, 1000.0).has_value());  // lease until 1010
  EXPECT_EQ(store->renewLease("a", 1, 1020.0), std::optional<bool>(false));
  EXPECT_FALSE(store->renewLease("a", 2, 1020.0).has_value());  // no such run
  EXPECT_TRUE(store->expireLeases(1015.0, 3).empty());          // renewed to 1020
  EXPECT_EQ(store->expireLeases(1021.0, 3), (std::vector<std::string>{"a"}));
  EXPECT_EQ(store->find("a")->status, JobStatus::kQueued);
  EXPECT_EQ(store->history("a").back().reason, "re-queued: its server stopped renewing its lease");

  const std::optional<JobRecord> second = claim(*store, 1022.0, "s2");
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->attempts, 2);
  EXPECT_EQ(second->server, "s2");
  // The first run, back from a pause: its lease is gone, its writes are dropped.
  EXPECT_FALSE(store->renewLease("a", 1, 1030.0).has_value());
  store->saveProgress("a", 1, {9, 1.0, 1.0, 1.0, 1.0, 1.0});
  EXPECT_FALSE(store->find("a")->progress.has_value());
  JobFinish f;
  f.documents = JobDocuments{"{\"first\": 1}", {}};
  EXPECT_FALSE(store->finish("a", 1, f, 1030.0));
  EXPECT_FALSE(store->requeue("a", 1, 1030.0, "shutdown"));
  EXPECT_EQ(store->find("a")->status, JobStatus::kRunning);
  EXPECT_FALSE(store->result("a").has_value());
  f.documents = JobDocuments{"{\"second\": 2}", {}};
  EXPECT_TRUE(store->finish("a", 2, f, 1031.0));
  EXPECT_EQ(store->result("a"), "{\"second\": 2}");
}

TEST_P(JobStoreContract, AJobWhoseRunsAllDieFailsAfterMaxAttemptsAndAPendingCancelIsKept) {
  const auto store = open();
  bool inserted = false;
  store->insert(newJob("poison"), inserted);
  store->insert(newJob("cancelled"), inserted);
  for (int attempt = 1; attempt <= 2; ++attempt) {
    ASSERT_EQ(claim(*store, 100.0 * attempt)->id, "poison");
    EXPECT_EQ(store->expireLeases(100.0 * attempt + 11.0, 2), (std::vector<std::string>{"poison"}));
  }
  const JobRecord poison = *store->find("poison");
  EXPECT_EQ(poison.status, JobStatus::kFailed);
  EXPECT_EQ(poison.attempts, 2);
  EXPECT_EQ(poison.error_code, "attempts_exhausted");
  EXPECT_GT(poison.finished_at, 0.0);
  EXPECT_NE(poison.error_message.find("each of its 2 runs"), std::string::npos)
      << poison.error_message;

  ASSERT_EQ(claim(*store, 500.0)->id, "cancelled");
  store->requestCancel("cancelled");
  EXPECT_EQ(store->renewLease("cancelled", 1, 515.0), std::optional<bool>(true));
  EXPECT_EQ(store->expireLeases(520.0, 3), (std::vector<std::string>{"cancelled"}));
  EXPECT_EQ(store->find("cancelled")->status, JobStatus::kCancelled);
  EXPECT_EQ(store->find("cancelled")->error_code, "cancelled");
}

TEST_P(JobStoreContract, SimultaneousClaimsTakeDifferentJobs) {
  const auto store = open();
  constexpr int kJobs = 8;
  bool inserted = false;
  for (int i = 0; i < kJobs; ++i)
    store->insert(newJob(std::string("j").append(std::to_string(i))), inserted);
  std::vector<std::string> ids(kJobs + 2);
  std::vector<std::thread> threads;
  for (int i = 0; i < kJobs + 2; ++i) {
    threads.emplace_back([&, i] {
      if (auto job = claim(*store, 1.0, std::string("s").append(std::to_string(i))))
        ids[i] = job->id;
    });
  }
  for (std::thread& t : threads) t.join();
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids[0], "");  // two claims found nothing
  EXPECT_EQ(ids[1], "");
  for (int i = 2; i < kJobs + 2; ++i)
    EXPECT_EQ(ids[i], std::string("j").append(std::to_string(i - 2)));
  EXPECT_EQ(store->queuedCount(), 0);
}

// A shutdown ends a wait for other servers' news at once (were it not so, this test would
// wait an hour and time out).
TEST_P(JobStoreContract, AWakeEndsAWaitForEvents) {
  const auto store = open();
  std::thread waker([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    store->wake();
  });
  const StoreEvents events = store->awaitEvents(3600.0);
  waker.join();
  EXPECT_FALSE(events.submitted);
  EXPECT_TRUE(events.cancelled.empty());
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
  ASSERT_TRUE(claim(*store, 1001.0).has_value());
  EXPECT_TRUE(changed());
  store->saveProgress("a", 1, JobProgress{1, 1.0, 2.0, 0.5, 1e-9, 0.2});
  EXPECT_TRUE(changed());
  store->requestCancel("a");
  EXPECT_TRUE(changed());
  EXPECT_TRUE(store->requeue("a", 1, 1002.0, "shutdown"));
  EXPECT_TRUE(changed());
  ASSERT_TRUE(claim(*store, 1003.0).has_value());
  EXPECT_TRUE(changed());
  JobFinish finish;
  finish.status = JobStatus::kCancelled;
  EXPECT_TRUE(store->finish("a", 2, finish, 1004.0));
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

// Two stores on one database are two servers: they claim different jobs, each hears of the
// other's submissions and cancels, and a start recovers only its own server's runs.
TEST_P(PostgresJobStoreTest, TwoServersShareTheQueue) {
  const auto a = open();
  const auto b = open();
  bool inserted = false;
  a->insert(newJob("j1"), inserted);
  StoreEvents heard = b->awaitEvents(5.0);
  EXPECT_TRUE(heard.submitted);
  b->insert(newJob("j2"), inserted);
  EXPECT_EQ(claim(*a, 1.0, "server-a")->id, "j1");
  EXPECT_EQ(claim(*b, 1.0, "server-b")->id, "j2");
  b->requestCancel("j1");
  std::vector<std::string> cancelled;  // after the submissions' notifications, the cancel's
  for (int i = 0; i < 10 && cancelled.empty(); ++i) cancelled = a->awaitEvents(5.0).cancelled;
  EXPECT_EQ(cancelled, (std::vector<std::string>{"j1"}));
  EXPECT_EQ(a->renewLease("j1", 1, 20.0), std::optional<bool>(true));
  // server-a restarts: its run ends, server-b's goes on.
  EXPECT_EQ(b->recover("server-a", 5.0, 3), (std::vector<std::string>{"j1"}));
  EXPECT_EQ(a->find("j1")->status, JobStatus::kCancelled);
  EXPECT_EQ(a->find("j2")->status, JobStatus::kRunning);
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
