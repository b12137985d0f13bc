// A second thread for one solve: the flight phase's integrations and the support phase's second
// part run on it while the support phase's first part runs on the solve's own thread
// (core/solver/phase_executor.hpp, core/solver/adjoint_gradient_impl.hpp). A job asks for it
// with `solver.threads: 2`; it is worth it only where a core is free, so the service's default
// is 1 (docs/solver.md has the figures).
#pragma once

#include <condition_variable>
#include <mutex>
#include <thread>

#include "core/solver/phase_executor.hpp"

namespace gaitopt::api {

class PhaseThread final : public PhaseExecutor {
 public:
  PhaseThread();
  ~PhaseThread() override;  // joins the thread
  PhaseThread(const PhaseThread&) = delete;
  PhaseThread& operator=(const PhaseThread&) = delete;

  // task.run(1) on the thread, task.run(0) on the caller's; returns when both have.
  void runBoth(PhaseTask& task) override;

 private:
  void loop();

  std::mutex mutex_;
  std::condition_variable wake_, done_;
  PhaseTask* task_ = nullptr;  // the work handed over, until it is done
  bool stop_ = false;
  std::thread thread_;  // last: started once the rest exists
};

}  // namespace gaitopt::api
