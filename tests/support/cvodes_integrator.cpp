#include "tests/support/cvodes_integrator.hpp"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <stdexcept>
#include <utility>

namespace gaitopt::testing {

namespace {
Eigen::Map<Eigen::VectorXd> view(N_Vector v) {
  return {N_VGetArrayPointer(v), static_cast<Eigen::Index>(N_VGetLength(v))};
}
}  // namespace

struct CvodesCallbacks {
  static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
    auto* self = static_cast<CvodesIntegrator*>(user_data);
    try {
      const Eigen::Map<Eigen::VectorXd> y_map = view(y);
      Eigen::Map<Eigen::VectorXd> ydot_map = view(ydot);
      self->rhs_(t, y_map, ydot_map);
      return ydot_map.allFinite() ? 0 : 1;  // > 0: recoverable, CVODE retries a smaller step
    } catch (...) {
      self->rhs_error_ = std::current_exception();
      return -1;  // unrecoverable
    }
  }

  // Keeps CVODE's message for the exception instead of printing it.
  static void error(int /*code*/, const char* module, const char* function, char* msg,
                    void* user_data) {
    auto* self = static_cast<CvodesIntegrator*>(user_data);
    self->last_error_ = std::string(module) + "::" + function + ": " + msg;
  }
};

CvodesIntegrator::CvodesIntegrator(int n, Rhs rhs, const CvodesOptions& options)
    : n_(n), rhs_(std::move(rhs)), options_(options) {
  if (n <= 0) throw std::invalid_argument("CvodesIntegrator: empty state");
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  context_ = ctx;
  y_ = N_VNew_Serial(n, ctx);
  if (y_ == nullptr) throw std::runtime_error("N_VNew_Serial failed");
  view(static_cast<N_Vector>(y_)).setZero();
  const bool adams = options_.method == CvodesOptions::Method::kAdams;
  cvode_mem_ = CVodeCreate(adams ? CV_ADAMS : CV_BDF, ctx);
  if (cvode_mem_ == nullptr) throw std::runtime_error("CVodeCreate failed");
}

CvodesIntegrator::~CvodesIntegrator() {
  if (cvode_mem_ != nullptr) CVodeFree(&cvode_mem_);
  if (nonlinear_solver_ != nullptr)
    SUNNonlinSolFree(static_cast<SUNNonlinearSolver>(nonlinear_solver_));
  if (linear_solver_ != nullptr) SUNLinSolFree(static_cast<SUNLinearSolver>(linear_solver_));
  if (matrix_ != nullptr) SUNMatDestroy(static_cast<SUNMatrix>(matrix_));
  if (y_ != nullptr) N_VDestroy(static_cast<N_Vector>(y_));
  if (context_ != nullptr) {
    SUNContext ctx = static_cast<SUNContext>(context_);
    SUNContext_Free(&ctx);
  }
}

void CvodesIntegrator::check(int flag, const char* call) const {
  if (flag >= 0) return;
  std::string message = std::string(call) + " failed: " + CVodeGetReturnFlagName(flag);
  if (!last_error_.empty()) message += " (" + last_error_ + ")";
  throw std::runtime_error(message);
}

void CvodesIntegrator::reset(double t0, const Eigen::Ref<const Eigen::VectorXd>& y0) {
  if (y0.size() != n_) throw std::invalid_argument("CvodesIntegrator::reset: wrong state size");
  N_Vector y = static_cast<N_Vector>(y_);
  view(y) = y0;
  t_ = t0;
  rhs_error_ = nullptr;
  last_error_.clear();
  if (initialized_) {
    check(CVodeReInit(cvode_mem_, t0, y), "CVodeReInit");
    return;
  }
  check(CVodeInit(cvode_mem_, &CvodesCallbacks::rhs, t0, y), "CVodeInit");
  check(CVodeSetUserData(cvode_mem_, this), "CVodeSetUserData");
  check(CVodeSetErrHandlerFn(cvode_mem_, &CvodesCallbacks::error, this), "CVodeSetErrHandlerFn");
  check(CVodeSStolerances(cvode_mem_, options_.rtol, options_.atol), "CVodeSStolerances");
  check(CVodeSetMaxNumSteps(cvode_mem_, options_.max_steps), "CVodeSetMaxNumSteps");
  if (options_.max_step > 0.0)
    check(CVodeSetMaxStep(cvode_mem_, options_.max_step), "CVodeSetMaxStep");
  SUNContext ctx = static_cast<SUNContext>(context_);
  if (options_.method == CvodesOptions::Method::kAdams) {
    SUNNonlinearSolver nls = SUNNonlinSol_FixedPoint(y, 0, ctx);
    if (nls == nullptr) throw std::runtime_error("SUNNonlinSol_FixedPoint failed");
    nonlinear_solver_ = nls;
    check(CVodeSetNonlinearSolver(cvode_mem_, nls), "CVodeSetNonlinearSolver");
  } else {
    SUNMatrix A = SUNDenseMatrix(n_, n_, ctx);
    if (A == nullptr) throw std::runtime_error("SUNDenseMatrix failed");
    matrix_ = A;
    SUNLinearSolver ls = SUNLinSol_Dense(y, A, ctx);
    if (ls == nullptr) throw std::runtime_error("SUNLinSol_Dense failed");
    linear_solver_ = ls;
    check(CVodeSetLinearSolver(cvode_mem_, ls, A), "CVodeSetLinearSolver");
  }
  initialized_ = true;
}

Eigen::VectorXd CvodesIntegrator::integrateTo(double t_out) {
  if (!initialized_) throw std::logic_error("CvodesIntegrator::integrateTo before reset");
  N_Vector y = static_cast<N_Vector>(y_);
  sunrealtype t_reached = t_;
  const int flag = CVode(cvode_mem_, t_out, y, &t_reached, CV_NORMAL);
  if (rhs_error_) std::rethrow_exception(std::exchange(rhs_error_, nullptr));
  check(flag, "CVode");
  t_ = t_reached;
  return view(y);
}

CvodesStats CvodesIntegrator::stats() const {
  CvodesStats s;
  if (!initialized_) return s;
  CVodeGetNumSteps(cvode_mem_, &s.steps);
  CVodeGetNumRhsEvals(cvode_mem_, &s.rhs_evals);
  CVodeGetNumErrTestFails(cvode_mem_, &s.error_test_fails);
  CVodeGetNumNonlinSolvConvFails(cvode_mem_, &s.nonlinear_conv_fails);
  return s;
}

}  // namespace gaitopt::testing
