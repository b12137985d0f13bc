// The forward solve of the adjoint method: the landing state (eq. 22-25), each part's share of
// the Bolza state with CVODES keeping checkpoints for the costate, the cost integrals, and the
// continuity residual with its derivative at the take-off state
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

AdjointStatus PhaseIntegration::forward(const Eigen::VectorXd& z_start,
                                        const Eigen::MatrixXd& controls, double rtol, double atol) {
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
  z_full = z_start;  // the other phase's rows stay there
  Eigen::Map<Eigen::VectorXd> y_all = view(y.get());
  y_all.head(rows) = z_start.segment(row0, rows);
  y_all(rows) = z_start(alpha_row);
  y_all.tail(n_integrals).setZero();
  // Interval by interval, each memory started at its first node from the previous one's end
  // state (stopping at the nodes of one memory instead made the following CVodeB crash in
  // SUNDIALS 6.4.1's checkpoint lookup). Each keeps its whole forward solution for the
  // backward solve: a solve that made a checkpoint (its store was full) grows the store and
  // runs again from the interval's start; the store's backward problem goes with it. Past
  // max_stored_steps the solve keeps its checkpoints, and the backward solve recomputes.
  for (Interval& interval : intervals) {
    void* cv = interval.mem.get();
    const double t0 = nodeTime(interval.first_node);
    const double t1 = nodeTime(interval.last_node);
    if (!interval.forward_ready) {
      GAITOPT_CV(CVodeInit(cv, &PhaseIntegration::rhs, t0, y.get()));
      GAITOPT_CV(CVodeSetUserData(cv, this));
      GAITOPT_CV(CVodeSetErrHandlerFn(cv, &PhaseIntegration::errorHandler, this));
      GAITOPT_CV(CVodeWFtolerances(cv, &PhaseIntegration::errorWeights));
      GAITOPT_CV(CVodeSetMaxNumSteps(cv, opt.max_steps));
      GAITOPT_CV(CVodeSetNonlinearSolver(cv, interval.nls.get()));
      interval.stored_steps = opt.checkpoint_steps;
      stored_steps += interval.stored_steps;
      GAITOPT_CV(CVodeAdjInit(cv, interval.stored_steps, CV_HERMITE));
      interval.forward_ready = true;
    } else {
      GAITOPT_CV(CVodeReInit(cv, t0, y.get()));
      GAITOPT_CV(CVodeAdjReInit(cv));
    }
    y_start = y_all;
    for (;;) {
      GAITOPT_CV(CVodeSetStopTime(cv, t1));
      sunrealtype t = t0;
      int checkpoints = 0;
      const int flag = CVodeF(cv, t1, y.get(), &t, CV_NORMAL, &checkpoints);
      if (flag < 0) {
        char where[64];
        std::snprintf(where, sizeof(where), "forward solve failed at tau = %.6g", t);
        return failure(where, flag);
      }
      long steps = 0, evaluations = 0;
      CVodeGetNumSteps(cv, &steps);
      CVodeGetNumRhsEvals(cv, &evaluations);
      stats.forward_steps += steps;
      stats.forward_rhs_evals += evaluations;
      if (checkpoints == 0) break;
      const long room = max_stored_steps - stored_steps;
      const long grown =
          std::min(std::max(2 * interval.stored_steps, steps + 1), interval.stored_steps + room);
      if (grown <= steps) break;  // beyond the bound: CVODES recomputes between checkpoints
      CVodeAdjFree(cv);
      stored_steps += grown - interval.stored_steps;
      interval.stored_steps = grown;
      GAITOPT_CV(CVodeAdjInit(cv, interval.stored_steps, CV_HERMITE));
      interval.backward_ready = false;
      interval.backward_tolerance = 0.0;
      y_all = y_start;
      GAITOPT_CV(CVodeReInit(cv, t0, y.get()));
    }
  }
  expand(y_all.data());
  z1 = z_full;
  for (int i = 0; i < n_integrals; ++i) integrals[i] = y_all(rows + 1 + i);
  return {};
}

void AdjointGradient::Impl::continuityResidual(bool jacobian) {
  // Eq. 20's take-off residual of the flight phase's end with the support coordinates the
  // second part starts from (two-sided) or the first part ends at: its base rows (the stance
  // foot's position and velocity) are c's. c's support rows are the mismatch of the two parts
  // at tau_m (one-sided: of the support phase's end and the flight phase's, as in eq. 20).
  z1 = late_start;
  if (!opt.two_sided_support)
    z1.segment(p.xs(), 2 * p.ns) = support_early.z1.segment(p.xs(), 2 * p.ns);
  takeoffResidual(p, ws, z1, c, jacobian ? &dc : nullptr);
  const int ns = p.ns, nq = p.nq;
  c.head(ns) = support_early.z1.segment(p.xs(), ns) - support_late.z1.segment(p.xs(), ns);
  c.segment(nq, ns) = support_early.z1.segment(p.xsd(), ns) - support_late.z1.segment(p.xsd(), ns);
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
  // A solve with derivatives at the inputs and tolerances of the last successful one finds its
  // integration in the CVODES memories already (the restoration's last forward solve is at the
  // point whose gradient is asked next): only the ends' derivatives, D and dc, are missing.
  const bool integrated = last_forward_ok && rtol == last_rtol && atol == last_atol &&
                          z0p == last_z0p && controlsV == V;
  last_forward_ok = false;
  if (integrated && gradient) {
    if (!landingState(p, ws, z0p, z0, &D))
      return failure("the landing state (eq. 22-25) failed", 0);
    continuityResidual(true);
    value = last_value;
    last_forward_ok = true;
    stats.forward_seconds = watch.seconds();
    return {};
  }
  V = controlsV;
  if (!landingState(p, ws, z0p, z0, gradient ? &D : nullptr) || !z0.allFinite())
    return failure("the landing state (eq. 22-25) failed", 0);

  pending_forward = true;
  pending_rtol = rtol;
  pending_atol = atol;
  runPhases();
  double integrals[4] = {0.0, 0.0, 0.0, 0.0};
  for (const PhaseIntegration* part : integrations) {
    stats.forward_steps += part->stats.forward_steps;
    stats.forward_rhs_evals += part->stats.forward_rhs_evals;
    for (int i = 0; i < n_integrals; ++i) integrals[i] += part->integrals[i];
  }
  stats.forward_seconds = watch.seconds();
  if (AdjointStatus status = phaseStatus(); !status.ok) return status;

  continuityResidual(gradient);
  value.running_cost = integrals[0];
  value.net_work = integrals[1];
  value.regularisation = integrals[2];
  value.physical_penalty = integrals[3];
  value.residual_norm = c.norm();
  value.penalty = opt.penalty_weight * c.squaredNorm();  // g of eq. 20
  value.objective =
      value.penalty + value.running_cost + value.regularisation + value.physical_penalty;
  if (!std::isfinite(value.objective)) return failure("non-finite objective", 0);
  last_forward_ok = true;
  last_rtol = rtol;
  last_atol = atol;
  last_z0p = z0p;
  last_value = value;
  return {};
}

}  // namespace gaitopt
