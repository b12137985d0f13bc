// The backward solve of the adjoint method: each phase's rows of the matrix costate (the
// gradient's column and one per take-off residual row) from tau = 1 to 0 with CVODES's adjoint
// module, the moments of its quadratures at the control nodes, and from their sums the gradient
// (eq. 33-34) and the take-off Jacobian (core/solver/adjoint_gradient_impl.hpp).
#include <algorithm>
#include <cmath>

#include "core/solver/adjoint_gradient_impl.hpp"
#include "core/solver/stopwatch.hpp"

namespace gaitopt {

using sundials::view;

AdjointStatus PhaseIntegration::backward(const Eigen::MatrixXd& lambda1, int first, int count,
                                         double tolerance) {
  first_column = first;
  column_count = count;
  stats.backward_steps = stats.backward_rhs_evals = 0;
  Eigen::Map<Eigen::MatrixXd> lambda(N_VGetArrayPointer(yB.get()), rows + 1, ncol);
  lambda.topRows(rows) = lambda1.middleRows(row0, rows);
  // alpha's costate collects both phases' shares; its terminal value is counted once.
  if (phase == Phases::kSupport)
    lambda.row(rows) = lambda1.row(alpha_row);
  else
    lambda.row(rows).setZero();
  // The inactive columns stay exactly zero but count in CVODES's RMS norms: scaling the
  // tolerances by sqrt(count / columns) makes the error test on the active ones exactly that
  // of a solve of those alone at `tolerance` (atol in the options' ratio to rtol).
  const double rtol = tolerance * std::sqrt(static_cast<double>(count) / ncol);
  const double atol = rtol * opt.atol_adjoint / opt.rtol_adjoint;
  cache_valid = false;
  // Through the intervals from the last to the first, each from the costate and the moments
  // the later one ended with; the moments read at each node by CVODES's interpolation
  // (CV_NORMAL: within a memory the step sequence is that of one call to its first node).
  view(qB.get()).setZero();
  node_moments.col(M - 1).setZero();
  for (auto it = intervals.rbegin(); it != intervals.rend(); ++it) {
    Interval& interval = *it;
    void* cv = interval.mem.get();
    const double t1 = nodeTime(interval.last_node);
    if (!interval.backward_ready) {
      // Adams with fixed-point iteration: the costate equation is linear and no stiffer than
      // the state's, and it needs no Newton matrix of the (nz x 15)-long stacked costate.
      GAITOPT_CV(CVodeCreateB(cv, CV_ADAMS, &interval.which));
      GAITOPT_CV(CVodeInitB(cv, interval.which, &PhaseIntegration::rhsB, t1, yB.get()));
      GAITOPT_CV(CVodeSetUserDataB(cv, interval.which, this));
      GAITOPT_CV(CVodeSetErrHandlerFn(CVodeGetAdjCVodeBmem(cv, interval.which),
                                      &PhaseIntegration::errorHandler, this));
      GAITOPT_CV(CVodeSetMaxNumStepsB(cv, interval.which, opt.max_steps));
      GAITOPT_CV(CVodeSetNonlinearSolverB(cv, interval.which, interval.nlsB.get()));
      GAITOPT_CV(CVodeSetNonlinConvCoef(CVodeGetAdjCVodeBmem(cv, interval.which),
                                        sundials::kFixedPointConvergence));
      GAITOPT_CV(CVodeQuadInitB(cv, interval.which, &PhaseIntegration::quadratureB, qB.get()));
      GAITOPT_CV(CVodeSetQuadErrConB(cv, interval.which, SUNTRUE));
      interval.backward_ready = true;
    } else {
      GAITOPT_CV(CVodeReInitB(cv, interval.which, t1, yB.get()));
      GAITOPT_CV(CVodeQuadReInitB(cv, interval.which, qB.get()));
    }
    if (rtol != interval.backward_tolerance) {
      GAITOPT_CV(CVodeSStolerancesB(cv, interval.which, rtol, atol));
      GAITOPT_CV(CVodeQuadSStolerancesB(cv, interval.which, rtol, atol));
      interval.backward_tolerance = rtol;
    }
    sunrealtype t = 0.0;
    for (int k = interval.last_node - 1; k >= interval.first_node; --k) {
      const int flag = CVodeB(cv, nodeTime(k), CV_NORMAL);
      if (flag < 0) return failure("backward (costate) solve failed", flag);
      GAITOPT_CV(CVodeGetQuadB(cv, interval.which, &t, qB.get()));
      node_moments.col(k) = view(qB.get());
    }
    GAITOPT_CV(CVodeGetB(cv, interval.which, &t, yB.get()));
    void* memB = CVodeGetAdjCVodeBmem(cv, interval.which);
    long steps = 0, evaluations = 0;
    CVodeGetNumSteps(memB, &steps);
    CVodeGetNumRhsEvals(memB, &evaluations);
    stats.backward_steps += steps;
    stats.backward_rhs_evals += evaluations;
  }
  return {};
}

AdjointStatus AdjointGradient::Impl::backward(int first, int count, double tolerance) {
  const Stopwatch watch;
  // Lambda(1): dphi/dz1 for the gradient (the penalty of eq. 20), dc_i/dz1 for row i of c.
  lambda1.setZero();
  if (first == 0) lambda1.col(0).noalias() = dc.transpose() * (2.0 * opt.penalty_weight * c);
  for (int j = std::max(first, 1); j < first + count; ++j)
    lambda1.col(j) = dc.row(j - 1).transpose();
  pending_forward = false;
  pending_first = first;
  pending_count = count;
  pending_tolerance = tolerance;
  runPhases();
  stats.backward_steps = stats.backward_rhs_evals = 0;
  for (const PhaseIntegration* integration : {&support, &flight}) {
    stats.backward_steps += integration->stats.backward_steps;
    stats.backward_rhs_evals += integration->stats.backward_rhs_evals;
  }
  stats.backward_seconds = watch.seconds();
  if (AdjointStatus status = phaseStatus(); !status.ok) return status;
  // The costate equation is linear: the two phases' solutions add up to the whole, alpha's row
  // the sum of both shares; each phase's moments are those of its own controls.
  lambda0.row(p.alpha()).setZero();
  for (const PhaseIntegration* phase : {&support, &flight}) {
    const Eigen::Map<const Eigen::MatrixXd> lambda(N_VGetArrayPointer(phase->yB.get()),
                                                   phase->rows + 1, ncol);
    lambda0.middleRows(phase->row0, phase->rows) = lambda.topRows(phase->rows);
    lambda0.row(p.alpha()) += lambda.row(phase->rows);
    const int na = phase->na, c0 = phase->control0;
    for (int j = 0; j < ncol; ++j) {
      node_moments.middleRows(2 * nv * j + c0, na) = phase->node_moments.middleRows(2 * na * j, na);
      node_moments.middleRows(2 * nv * j + nv + c0, na) =
          phase->node_moments.middleRows(2 * na * j + na, na);
    }
  }
  return {};
}

void AdjointGradient::Impl::hatIntegrals(int column,
                                         Eigen::Ref<Eigen::MatrixXd> node_integrals) const {
  // On [tau_k, tau_k+1] with w = (tau - tau_k) / h: int g w = (I1 - tau_k I0) / h goes to node
  // k + 1, int g (1 - w) = I0 - int g w to node k (I0 = int g, I1 = int g tau there).
  const double h = 1.0 / (M - 1);
  const int row = 2 * nv * column;
  node_integrals.setZero();
  for (int k = 0; k + 1 < M; ++k) {
    const double tau_k = k * h;
    for (int j = 0; j < nv; ++j) {
      const double I0 = node_moments(row + j, k) - node_moments(row + j, k + 1);
      const double I1 = node_moments(row + nv + j, k) - node_moments(row + nv + j, k + 1);
      const double upper = (I1 - tau_k * I0) / h;
      node_integrals(k, j) += I0 - upper;
      node_integrals(k + 1, j) += upper;
    }
  }
}

AdjointStatus AdjointGradient::Impl::gradientFromColumn0(Eigen::VectorXd& grad_z0p,
                                                         Eigen::MatrixXd& grad_V) {
  grad_z0p.resize(p.nz0());
  grad_V.resize(M, nv);
  grad_z0p.noalias() = D.transpose() * lambda0.col(0);  // eq. 33
  hatIntegrals(0, grad_V);                              // eq. 34
  if (!grad_z0p.allFinite() || !grad_V.allFinite()) return failure("non-finite gradient", 0);
  return {};
}

AdjointStatus AdjointGradient::Impl::jacobianFromColumns(Eigen::MatrixXd& dc_dz0p,
                                                         Eigen::MatrixXd& dc_dV) {
  dc_dz0p.noalias() = lambda0.rightCols(nc).transpose() * D;  // eq. 33 per row of c
  dc_dV.resize(nc, M * nv);
  for (int i = 0; i < nc; ++i) {  // eq. 34 per row of c
    hatIntegrals(1 + i, scratch_V);
    dc_dV.row(i) = scratch_V.reshaped().transpose();
  }
  if (!dc_dz0p.allFinite() || !dc_dV.allFinite()) return failure("non-finite Jacobian", 0);
  return {};
}

}  // namespace gaitopt
