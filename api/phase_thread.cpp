#include "api/phase_thread.hpp"

namespace gaitopt::api {

PhaseThread::PhaseThread() : thread_([this] { loop(); }) {}

PhaseThread::~PhaseThread() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void PhaseThread::runBoth(PhaseTask& task) {
  {
    const std::lock_guard lock(mutex_);
    task_ = &task;
  }
  wake_.notify_one();
  task.run(0);
  std::unique_lock lock(mutex_);
  done_.wait(lock, [this] { return task_ == nullptr; });
}

void PhaseThread::loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || task_ != nullptr; });
    if (task_ == nullptr) return;  // stopped with nothing handed over
    PhaseTask* task = task_;
    lock.unlock();
    task->run(1);
    lock.lock();
    task_ = nullptr;
    done_.notify_one();
  }
}

}  // namespace gaitopt::api
