// Wall-clock time since a start, the one clock of the solver's timings and deadlines.
#pragma once

#include <chrono>

namespace gaitopt {

class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace gaitopt
