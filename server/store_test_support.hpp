// What the store tests share: a database file per test, removed with its WAL and shared-memory
// files, and a queued job to insert.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "server/job_record.hpp"

namespace gaitopt::server::testing {

// A file in gtest's temporary folder named after the running test (`base`, when given, instead
// of the test's name), removed on construction and destruction.
class TestDatabaseFile {
 public:
  explicit TestDatabaseFile(std::string base = "") {
    if (base.empty()) base = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    path_ = (std::filesystem::path(::testing::TempDir()) / (base + ".db")).string();
    remove();
  }
  ~TestDatabaseFile() { remove(); }
  TestDatabaseFile(const TestDatabaseFile&) = delete;
  TestDatabaseFile& operator=(const TestDatabaseFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  void remove() const {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + suffix);
  }
  std::string path_;
};

// A job as a submission leaves it for insert(): the given id and key, a small spec.
inline JobRecord newJob(const std::string& id, const std::string& key = "") {
  JobRecord j;
  j.id = id;
  j.spec = R"({"gait": {"stride": 0.5}})";
  j.idempotency_key = key;
  j.created_at = 1000.0;
  return j;
}

}  // namespace gaitopt::server::testing
