#include "server/job_document_cache.hpp"

#include <gtest/gtest.h>

#include "server/http_response.hpp"
#include "server/job_json.hpp"
#include "server/sqlite_job_store.hpp"
#include "server/store_test_support.hpp"

namespace gaitopt::server {
namespace {

// The real store, with its reads of a job's history counted: a document served from the cache
// reads none.
class CountingStore final : public JobStore {
 public:
  explicit CountingStore(const std::string& path) : store_(path) {}
  JobRecord insert(const JobRecord& job, bool& inserted) override {
    return store_.insert(job, inserted);
  }
  std::optional<JobRecord> find(const std::string& id) override { return store_.find(id); }
  std::optional<JobRecord> findByIdempotencyKey(const std::string& key) override {
    return store_.findByIdempotencyKey(key);
  }
  JobPage list(std::optional<JobStatus> status, std::optional<std::int64_t> before,
               int limit) override {
    return store_.list(status, before, limit);
  }
  std::vector<StatusChange> history(const std::string& id) override {
    ++history_reads;
    return store_.history(id);
  }
  std::optional<JobRecord> claim(const std::string& owner, double at, double lease_until) override {
    return store_.claim(owner, at, lease_until);
  }
  std::optional<bool> renewLease(const std::string& id, int attempt, double until) override {
    return store_.renewLease(id, attempt, until);
  }
  void saveProgress(const std::string& id, int attempt, const JobProgress& p) override {
    store_.saveProgress(id, attempt, p);
  }
  bool finish(const std::string& id, int attempt, const JobFinish& f, double at) override {
    return store_.finish(id, attempt, f, at);
  }
  bool cancelQueued(const std::string& id, double at) override {
    return store_.cancelQueued(id, at);
  }
  void requestCancel(const std::string& id) override { store_.requestCancel(id); }
  bool requeue(const std::string& id, int attempt, double at, const std::string& reason) override {
    return store_.requeue(id, attempt, at, reason);
  }
  std::vector<std::string> expireLeases(double at, int max_attempts) override {
    return store_.expireLeases(at, max_attempts);
  }
  std::vector<std::string> recover(const std::string& owner, double at, int max_attempts) override {
    return store_.recover(owner, at, max_attempts);
  }
  std::int64_t queuedCount() override { return store_.queuedCount(); }
  std::optional<std::string> result(const std::string& id) override { return store_.result(id); }
  std::optional<std::string> figure(const std::string& id, const std::string& name) override {
    return store_.figure(id, name);
  }
  std::vector<std::string> figureNames(const std::string& id) override {
    return store_.figureNames(id);
  }
  int history_reads = 0;

 private:
  SqliteJobStore store_;
};

class JobDocumentCacheTest : public ::testing::Test {
 protected:
  void SetUp() override { store_ = std::make_unique<CountingStore>(file_.path()); }
  void TearDown() override { store_.reset(); }
  void insert(const std::string& id) {
    JobRecord j;
    j.id = id;
    j.spec = R"({"model": {"bundled": "five_link"}, "gait": {"stride": 0.5, "period": 0.5}})";
    j.created_at = 1000.0;
    bool inserted = false;
    store_->insert(j, inserted);
  }
  // What the cache must serve: the document rendered afresh from the store.
  std::string fresh(const std::string& id, double now) {
    const JobRecord job = *store_->find(id);
    return renderJson(jobDetailJson(*store_, job, now));
  }
  std::string cached(JobDocumentCache& cache, const std::string& id, double now) {
    return cache.detail(*store_, *store_->find(id), now);
  }
  testing::TestDatabaseFile file_;
  std::unique_ptr<CountingStore> store_;
};

TEST_F(JobDocumentCacheTest, AnUnchangedJobIsServedFromTheCacheAndEveryChangeIsSeen) {
  JobDocumentCache cache;
  insert("a");
  EXPECT_EQ(cached(cache, "a", 1001.0), fresh("a", 1001.0));
  store_->history_reads = 0;
  EXPECT_EQ(cached(cache, "a", 1002.0), fresh("a", 1002.0));
  EXPECT_EQ(store_->history_reads, 1);  // the fresh rendering's only

  // Every change of the job reaches the next read.
  ASSERT_TRUE(store_->claim("s", 1003.0, 1013.0).has_value());
  EXPECT_EQ(cached(cache, "a", 1004.0), fresh("a", 1004.0));
  store_->saveProgress("a", 1, JobProgress{3, 1.5, 2.5, 0.1, 1e-8, 0.9});
  EXPECT_EQ(cached(cache, "a", 1005.0), fresh("a", 1005.0));
  // A running job's elapsed time is its own per read, without a new read of the store.
  store_->history_reads = 0;
  const std::string later = cached(cache, "a", 1010.5);
  EXPECT_EQ(store_->history_reads, 0);
  EXPECT_EQ(later, fresh("a", 1010.5));
  EXPECT_NE(later.find("\"elapsed_seconds\": 7.5"), std::string::npos) << later;
  store_->requestCancel("a");
  EXPECT_EQ(cached(cache, "a", 1011.0), fresh("a", 1011.0));
  JobFinish finish;
  finish.status = JobStatus::kSucceeded;
  finish.termination = "converged";
  finish.documents = JobDocuments{"{}", {{"energy", "<svg/>"}}};
  store_->finish("a", 1, finish, 1012.0);
  const std::string done = cached(cache, "a", 1013.0);
  EXPECT_EQ(done, fresh("a", 1013.0));
  EXPECT_NE(done.find("/v1/jobs/a/plots/energy.svg"), std::string::npos) << done;
  EXPECT_NE(done.find("\"succeeded\""), std::string::npos);
}

TEST_F(JobDocumentCacheTest, KeepsAtMostItsCapacityAndRebuildsWhatItEvicted) {
  JobDocumentCache cache(2);
  for (const char* id : {"a", "b", "c"}) {
    insert(id);
    EXPECT_EQ(cached(cache, id, 1001.0), fresh(id, 1001.0));
  }
  store_->history_reads = 0;
  EXPECT_EQ(cached(cache, "c", 1001.0), fresh("c", 1001.0));  // kept: 1 read, the fresh one
  EXPECT_EQ(store_->history_reads, 1);
  store_->history_reads = 0;
  EXPECT_EQ(cached(cache, "a", 1001.0), fresh("a", 1001.0));  // evicted: rebuilt
  EXPECT_EQ(store_->history_reads, 2);
}

}  // namespace
}  // namespace gaitopt::server
