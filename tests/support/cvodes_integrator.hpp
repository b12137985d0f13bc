// A thin RAII wrapper of SUNDIALS CVODES for the tests: integrates y' = f(t, y) with Eigen
// vectors, so tests compare the dynamics against an independent, error-controlled integrator
// instead of a hand-written one.
#pragma once

#include <Eigen/Core>
#include <exception>
#include <functional>
#include <string>

namespace gaitopt::testing {

struct CvodesOptions {
  enum class Method {
    kAdams,  // Adams-Moulton with the fixed-point (functional) nonlinear solver: non-stiff
    kBdf,    // BDF with Newton iterations on a dense linear solver (difference-quotient Jacobian)
  };
  Method method = Method::kAdams;
  double rtol = 1e-12;
  double atol = 1e-12;         // scalar absolute tolerance, all components
  long max_steps = 1'000'000;  // per call of integrateTo (CVODE's default is 500)
  double max_step = 0.0;       // largest step [s]; 0 = unlimited
};

// Counters of the integration since the last reset.
struct CvodesStats {
  long steps = 0;
  long rhs_evals = 0;
  long error_test_fails = 0;
  long nonlinear_conv_fails = 0;
};

class CvodesIntegrator {
 public:
  // ydot = f(t, y); both of size n. An exception thrown by f stops the integration and is
  // rethrown from integrateTo.
  using Rhs = std::function<void(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
                                 Eigen::Ref<Eigen::VectorXd> ydot)>;

  CvodesIntegrator(int n, Rhs rhs, const CvodesOptions& options = {});
  ~CvodesIntegrator();
  CvodesIntegrator(const CvodesIntegrator&) = delete;
  CvodesIntegrator& operator=(const CvodesIntegrator&) = delete;

  // Restarts the integration at (t0, y0) (size n).
  void reset(double t0, const Eigen::Ref<const Eigen::VectorXd>& y0);

  // Integrates to t_out (past the current time) and returns the state there, interpolated by
  // CVODE from its own steps (CV_NORMAL). Throws std::runtime_error when CVODE fails.
  Eigen::VectorXd integrateTo(double t_out);

  double time() const { return t_; }
  CvodesStats stats() const;

 private:
  friend struct CvodesCallbacks;  // the C callbacks, in the .cpp
  void check(int flag, const char* call) const;

  int n_;
  Rhs rhs_;
  CvodesOptions options_;
  double t_ = 0.0;
  bool initialized_ = false;
  // SUNDIALS handles, opaque here so that the header needs no SUNDIALS include.
  void* context_ = nullptr;
  void* cvode_mem_ = nullptr;
  void* y_ = nullptr;
  void* matrix_ = nullptr;
  void* linear_solver_ = nullptr;
  void* nonlinear_solver_ = nullptr;
  std::exception_ptr rhs_error_;
  std::string last_error_;
};

}  // namespace gaitopt::testing
