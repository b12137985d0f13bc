// How the two phases of one evaluation are integrated: one after the other, or at the same time
// on a second thread. The core starts no thread of its own: a caller with a free core passes an
// executor that owns one (api/phase_thread.hpp), and without one the phases run in turn on the
// caller's thread. The two phases' solves share nothing but read-only inputs, so the results
// are the same bit for bit either way.
#pragma once

namespace gaitopt {

// The work of one side: run(0) the support phase's first part, run(1) the flight phase's and
// the support phase's second part (core/solver/adjoint_gradient_impl.hpp). It does not throw
// (failures are kept in the task).
class PhaseTask {
 public:
  virtual void run(int phase) = 0;

 protected:
  ~PhaseTask() = default;
};

class PhaseExecutor {
 public:
  virtual ~PhaseExecutor() = default;
  // Runs task.run(0) and task.run(1), each once, and returns when both have returned. Called
  // from one thread at a time.
  virtual void runBoth(PhaseTask& task) = 0;
};

}  // namespace gaitopt
