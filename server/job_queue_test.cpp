#include "server/job_queue.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace gaitopt::server {
namespace {

TEST(JobQueue, FifoBoundedAndForcedPushesForRecoveredJobs) {
  JobQueue q(2);
  EXPECT_TRUE(q.push("a"));
  EXPECT_TRUE(q.push("b"));
  EXPECT_TRUE(q.full());
  EXPECT_FALSE(q.push("c"));
  EXPECT_TRUE(q.push("r", /*force=*/true));  // accepted before a restart: never refused
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(q.pop(), "a");
  EXPECT_EQ(q.pop(), "b");
  EXPECT_EQ(q.pop(), "r");
  EXPECT_EQ(q.size(), 0u);
}

TEST(JobQueue, RemoveTakesACancelledJobOut) {
  JobQueue q(4);
  q.push("a");
  q.push("b");
  q.push("c");
  EXPECT_TRUE(q.remove("b"));
  EXPECT_FALSE(q.remove("b"));
  EXPECT_EQ(q.pop(), "a");
  EXPECT_EQ(q.pop(), "c");
}

TEST(JobQueue, CloseWakesAWaitingPopAndRefusesPushes) {
  JobQueue q(4);
  std::optional<std::string> got = "unset";
  std::thread waiter([&] { got = q.pop(); });
  q.close();
  waiter.join();
  EXPECT_FALSE(got.has_value());
  EXPECT_FALSE(q.push("late", true));
}

}  // namespace
}  // namespace gaitopt::server
