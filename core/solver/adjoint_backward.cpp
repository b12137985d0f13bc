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
  source_column = first == 0 ? 0 : -1;
  Eigen::Map<Eigen::MatrixXd> lambda(N_VGetArrayPointer(yB.get()), rows + 1, ncol);
  lambda.topRows(rows) = lambda1.middleRows(row0, rows);
  // alpha's costate collects every part's share; its terminal value is counted once.
  if (carries_alpha)
    lambda.row(rows) = lambda1.row(alpha_row);
  else
    lambda.row(rows).setZero();
  view(qB.get()).setZero();
  return integrateBackward(tolerance);
}

AdjointStatus PhaseIntegration::backwardAfter(const PhaseIntegration& later, int first, int count,
                                              double tolerance) {
  first_column = first;
  column_count = count;
  source_column = first == 0 ? 0 : -1;
  view(yB.get()) = view(later.yB.get());
  view(qB.get()) = view(later.qB.get());
  return integrateBackward(tolerance);
}

AdjointStatus PhaseIntegration::backwardBasis(bool source, double tolerance) {
  first_column = 0;
  column_count = rows + 1 + (source ? 1 : 0);
  source_column = source ? rows + 1 : -1;
  Eigen::Map<Eigen::MatrixXd> lambda(N_VGetArrayPointer(yB.get()), rows + 1, ncol);
  lambda.setZero();
  lambda.leftCols(rows + 1).setIdentity();
  view(qB.get()).setZero();
  return integrateBackward(tolerance);
}

AdjointStatus PhaseIntegration::integrateBackward(double tolerance) {
  stats.backward_steps = stats.backward_rhs_evals = 0;
  // The inactive columns stay exactly zero but count in CVODES's RMS norms: scaling the
  // tolerances by sqrt(count / columns) makes the error test on the active ones exactly that
  // of a solve of those alone at `tolerance` (atol in the options' ratio to rtol).
  const double rtol = tolerance * std::sqrt(static_cast<double>(column_count) / ncol);
  const double atol = rtol * opt.atol_adjoint / opt.rtol_adjoint;
  cache_valid = false;
  // Through the intervals from the last to the first, each from the costate and the moments
  // the later one ended with; the moments read at each node by CVODES's interpolation
  // (CV_NORMAL: within a memory the step sequence is that of one call to its first node).
  node_moments.col(last_node) = view(qB.get());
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
  // The basis of the support costate on [0, tau_m] has a column per row of the phase's backward
  // state (and one for the source): worth it only when the columns asked are at least as many.
  pending_basis = split && support_early.rows + 1 + (first == 0 ? 1 : 0) <= count;
  runPhases();
  stats.backward_steps = stats.backward_rhs_evals = 0;
  for (const PhaseIntegration* part : integrations) {
    stats.backward_steps += part->stats.backward_steps;
    stats.backward_rhs_evals += part->stats.backward_rhs_evals;
  }
  stats.backward_seconds = watch.seconds();
  if (AdjointStatus status = phaseStatus(); !status.ok) return status;
  combineSupport();
  // The costate equation is linear: the two phases' solutions add up to the whole, alpha's row
  // the sum of both shares; each phase's moments are those of its own controls.
  const int rs = support_early.rows;
  lambda0.middleRows(p.xs(), rs) = support_lambda0.topRows(rs);
  lambda0.row(p.alpha()) = support_lambda0.row(rs);
  lambda0.middleRows(flight.row0, flight.rows) = flight.costate().topRows(flight.rows);
  lambda0.row(p.alpha()) += flight.costate().row(flight.rows);
  const int na = p.model->n_actuated;
  for (const auto& [moments, c0] : {std::pair{&support_moments, support_early.control0},
                                    std::pair{&flight.node_moments, flight.control0}}) {
    for (int j = 0; j < ncol; ++j) {
      node_moments.middleRows(2 * nv * j + c0, na) = moments->middleRows(2 * na * j, na);
      node_moments.middleRows(2 * nv * j + nv + c0, na) = moments->middleRows(2 * na * j + na, na);
    }
  }
  return {};
}

void AdjointGradient::Impl::combineSupport() {
  const int k_m = split_node;
  if (!split || !pending_basis) {
    // One costate through both parts (or the whole phase in one): the earlier part's moments
    // continue the later one's.
    support_lambda0 = support_early.costate();
    support_moments = support_early.node_moments;
    if (split) support_moments.rightCols(M - k_m) = support_late.node_moments.rightCols(M - k_m);
    return;
  }
  // lambda(0) = Psi(0) lambda(tau_m) + r(0) per column, and the moments on [0, tau_m] likewise,
  // after the later part's moments at tau_m (coefficient-wise products: no GEMM workspace).
  const int basis = support_early.rows + 1;
  const int na = support_early.na;
  const auto lambda_m = support_late.costate();
  const auto psi = support_early.costate();
  const int first = pending_first, count = pending_count;
  support_lambda0.setZero();
  support_lambda0.middleCols(first, count).noalias() =
      psi.leftCols(basis).lazyProduct(lambda_m.middleCols(first, count));
  if (first == 0) support_lambda0.col(0) += psi.col(basis);
  support_moments.setZero();
  support_moments.rightCols(M - k_m) = support_late.node_moments.rightCols(M - k_m);
  for (int k = 0; k < k_m; ++k) {
    const Eigen::Map<const Eigen::MatrixXd> early(support_early.node_moments.col(k).data(), 2 * na,
                                                  ncol);
    const Eigen::Map<const Eigen::MatrixXd> at_m(support_late.node_moments.col(k_m).data(), 2 * na,
                                                 ncol);
    Eigen::Map<Eigen::MatrixXd> out(support_moments.col(k).data(), 2 * na, ncol);
    out.middleCols(first, count) = at_m.middleCols(first, count);
    out.middleCols(first, count).noalias() +=
        early.leftCols(basis).lazyProduct(lambda_m.middleCols(first, count));
    if (first == 0) out.col(0) += early.col(basis);
  }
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
