#include "server/job_queue.hpp"

#include <algorithm>

namespace gaitopt::server {

bool JobQueue::push(const std::string& id, bool force) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closed_ || (!force && ids_.size() >= capacity_)) return false;
    ids_.push_back(id);
  }
  ready_.notify_one();
  return true;
}

std::optional<std::string> JobQueue::pop() {
  std::unique_lock<std::mutex> lock(mutex_);
  ready_.wait(lock, [&] { return closed_ || !ids_.empty(); });
  if (closed_) return std::nullopt;
  std::string id = std::move(ids_.front());
  ids_.pop_front();
  return id;
}

bool JobQueue::remove(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = std::find(ids_.begin(), ids_.end(), id);
  if (it == ids_.end()) return false;
  ids_.erase(it);
  return true;
}

void JobQueue::close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  ready_.notify_all();
}

std::size_t JobQueue::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return ids_.size();
}

bool JobQueue::full() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return ids_.size() >= capacity_;
}

}  // namespace gaitopt::server
