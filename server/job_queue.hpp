// The bounded FIFO of job ids between the HTTP threads (which push) and the solver threads
// (which pop). Thread-safe.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>
#include <string>

namespace gaitopt::server {

class JobQueue {
 public:
  explicit JobQueue(std::size_t capacity) : capacity_(capacity) {}

  // False when the queue is full (or closed). `force` ignores the capacity: jobs re-queued
  // after a restart were accepted already and are never refused.
  bool push(const std::string& id, bool force = false);
  // Blocks until an id is available (oldest first) or the queue is closed (nullopt).
  std::optional<std::string> pop();
  // Removes a queued id (a cancelled job); false when it is not in the queue.
  bool remove(const std::string& id);
  // Wakes every pop() with nullopt; later pushes fail.
  void close();

  std::size_t size() const;
  bool full() const;
  std::size_t capacity() const { return capacity_; }

 private:
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::string> ids_;
  bool closed_ = false;
};

}  // namespace gaitopt::server
