#include "server/job_store.hpp"

#include <chrono>

namespace gaitopt::server {

StoreEvents JobStore::awaitEvents(double timeout) {
  std::unique_lock<std::mutex> lock(events_mutex_);
  events_woken_.wait_for(lock, std::chrono::duration<double>(timeout), [&] { return woken_; });
  woken_ = false;
  return {};
}

void JobStore::wake() {
  {
    std::lock_guard<std::mutex> lock(events_mutex_);
    woken_ = true;
  }
  events_woken_.notify_all();
}

}  // namespace gaitopt::server
