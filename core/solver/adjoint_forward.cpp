// The forward solve of the adjoint method: the landing state (eq. 22-25), each phase's share of
// the Bolza state on tau in [0, 1] with CVODES keeping checkpoints for the costate, the cost
// integrals, and the take-off residual with its derivative at z1
// (core/solver/adjoint_gradient_impl.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/problem/landing_state.hpp"
#include "core/problem/takeoff_continuity.hpp"
#include "core/solver/adjoint_gradient_impl.hpp"
#include "core/solver/stopwatch.hpp"

namespace gaitopt {

using sundials::view;

AdjointStatus PhaseIntegration::forward(const Eigen::VectorXd& z0, const Eigen::MatrixXd& controls,
                                        double rtol, double atol) {
  dynamics_failed = false;
  cancelled = false;
  dynamics_message.clear();
  cvodes_message.clear();
  cache_valid = false;
  stats = AdjointStats{};
  forward_rtol = rtol;  // read by errorWeights
  forward_atol = atol;
  integral_rtol = std::max(rtol, opt.integral_tolerance);
  integral_atol = std::max(atol, opt.integral_tolerance);
  V = &controls;
  z_full = z0;  // the other phase's rows stay there
  Eigen::Map<Eigen::VectorXd> y_all = view(y.get());
  y_all.head(rows) = z0.segment(row0, rows);
  y_all(rows) = z0(alpha_row);
  y_all.tail(n_integrals).setZero();
  if (!forward_ready) {
    GAITOPT_CV(CVodeInit(mem.get(), &PhaseIntegration::rhs, 0.0, y.get()));
    GAITOPT_CV(CVodeSetUserData(mem.get(), this));
    GAITOPT_CV(CVodeSetErrHandlerFn(mem.get(), &PhaseIntegration::errorHandler, this));
    GAITOPT_CV(CVodeWFtolerances(mem.get(), &PhaseIntegration::errorWeights));
    GAITOPT_CV(CVodeSetMaxNumSteps(mem.get(), opt.max_steps));
    GAITOPT_CV(CVodeSetNonlinearSolver(mem.get(), nls.get()));
    GAITOPT_CV(CVodeAdjInit(mem.get(), opt.checkpoint_steps, CV_HERMITE));
    forward_ready = true;
  } else {
    GAITOPT_CV(CVodeReInit(mem.get(), 0.0, y.get()));
    GAITOPT_CV(CVodeAdjReInit(mem.get()));
  }

  // One integration over [0, 1], the kinks of v at the nodes left to the step-size control.
  // (Stopping at the nodes with CVodeSetStopTime and several CVodeF calls made the following
  // CVodeB crash in SUNDIALS 6.4.1's checkpoint lookup; the gradient check passes without it.)
  GAITOPT_CV(CVodeSetStopTime(mem.get(), 1.0));
  sunrealtype t = 0.0;
  int checkpoints = 0;
  const int flag = CVodeF(mem.get(), 1.0, y.get(), &t, CV_NORMAL, &checkpoints);
  if (flag < 0) {
    char where[64];
    std::snprintf(where, sizeof(where), "forward solve failed at tau = %.6g", t);
    return failure(where, flag);
  }
  CVodeGetNumSteps(mem.get(), &stats.forward_steps);
  CVodeGetNumRhsEvals(mem.get(), &stats.forward_rhs_evals);
  expand(y_all.data());
  z1 = z_full;
  for (int i = 0; i < n_integrals; ++i) integrals[i] = y_all(rows + 1 + i);
  return {};
}

AdjointStatus AdjointGradient::Impl::forward(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                                             const Eigen::Ref<const Eigen::MatrixXd>& controlsV,
                                             ObjectiveValue& value, bool gradient, double rtol,
                                             double atol) {
  const Stopwatch watch;
  stats = AdjointStats{};
  if (z0p.size() != p.nz0()) return failure("z0' has the wrong size", 0);
  if (controlsV.rows() != M || controlsV.cols() != nv)
    return failure("the control matrix V has the wrong shape", 0);
  if (!z0p.allFinite() || !controlsV.allFinite()) return failure("non-finite z0' or V", 0);
  V = controlsV;
  if (!landingState(p, ws, z0p, z0, gradient ? &D : nullptr) || !z0.allFinite())
    return failure("the landing state (eq. 22-25) failed", 0);

  pending_forward = true;
  pending_rtol = rtol;
  pending_atol = atol;
  runPhases();
  double integrals[4] = {0.0, 0.0, 0.0, 0.0};
  z1 = z0;  // alpha is constant (eq. 16)
  for (const PhaseIntegration* integration : {&support, &flight}) {
    stats.forward_steps += integration->stats.forward_steps;
    stats.forward_rhs_evals += integration->stats.forward_rhs_evals;
    z1.segment(integration->row0, integration->rows) =
        integration->z1.segment(integration->row0, integration->rows);
    for (int i = 0; i < n_integrals; ++i) integrals[i] += integration->integrals[i];
  }
  stats.forward_seconds = watch.seconds();
  if (AdjointStatus status = phaseStatus(); !status.ok) return status;

  takeoffResidual(p, ws, z1, c, gradient ? &dc : nullptr);
  value.running_cost = integrals[0];
  value.net_work = integrals[1];
  value.regularisation = integrals[2];
  value.physical_penalty = integrals[3];
  value.residual_norm = c.norm();
  value.penalty = opt.penalty_weight * c.squaredNorm();  // g of eq. 20
  value.objective =
      value.penalty + value.running_cost + value.regularisation + value.physical_penalty;
  if (!std::isfinite(value.objective)) return failure("non-finite objective", 0);
  return {};
}

}  // namespace gaitopt
