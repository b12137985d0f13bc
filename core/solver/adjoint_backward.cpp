// The backward solve of the adjoint method: each part's rows of the matrix costate (the
// gradient's column and one per continuity residual row) from its end back to its start with
// CVODES's adjoint module, the moments of its quadratures at the control nodes, and from their
// sums the gradient (eq. 33-34) and the take-off Jacobian (core/solver/adjoint_gradient_impl.hpp).
#include <algorithm>
#include <cmath>

#include "core/solver/adjoint_gradient_impl.hpp"
#include "core/solver/stopwatch.hpp"

namespace gaitopt {

using sundials::view;

AdjointStatus PhaseIntegration::backward(const Eigen::MatrixXd& terminal, int first, int count,
                                         double tolerance) {
  first_column = first;
  column_count = count;
  Eigen::Map<Eigen::MatrixXd>(N_VGetArrayPointer(yB.get()), rows + 1, ncol) = terminal;
  view(qB.get()).setZero();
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
  // Backward in tau the moments run from tau_m up: each node's is taken negative, so that the
  // differences between nodes are the integrals over tau as the forward parts' are.
  const double sign = reversed ? -1.0 : 1.0;
  const int step = reversed ? -1 : 1;  // from one node to the next in integration order
  node_moments.col(last_node).setZero();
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
    for (int k = interval.last_node - step; k != interval.first_node - step; k -= step) {
      const int flag = CVodeB(cv, nodeTime(k), CV_NORMAL);
      if (flag < 0) return failure("backward (costate) solve failed", flag);
      GAITOPT_CV(CVodeGetQuadB(cv, interval.which, &t, qB.get()));
      node_moments.col(k) = sign * view(qB.get());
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
  // dphi/dc: the penalty of eq. 20 for the gradient, row i of c for column 1 + i.
  dphi_dc.setZero();
  if (first == 0) dphi_dc.col(0) = 2.0 * opt.penalty_weight * c;
  for (int j = std::max(first, 1); j < first + count; ++j) dphi_dc(j - 1, j) = 1.0;
  // The parts' terminal values. c's support rows are the first part's state at tau_m less the
  // second's; its base rows depend on the flight phase's end, directly and through the support
  // coordinates z1 holds (the second part's start, or one-sided the first part's end). The
  // second part's own share through its start is added once its costate is solved (run()).
  // alpha's row starts at zero in every part.
  const int ns = p.ns, nq = p.nq;
  dphi_base = dphi_dc;
  dphi_base.topRows(ns).setZero();
  dphi_base.middleRows(nq, ns).setZero();
  terminal_early.setZero();
  terminal_early.topRows(ns) = dphi_dc.topRows(ns);
  terminal_early.middleRows(ns, ns) = dphi_dc.middleRows(nq, ns);
  terminal_late.setZero();
  terminal_late.topRows(2 * ns) = -terminal_early.topRows(2 * ns);
  terminal_flight.setZero();
  terminal_flight.topRows(2 * nq).noalias() =
      dc.middleCols(p.xf(), 2 * nq).transpose().lazyProduct(dphi_base);
  if (opt.two_sided_support) {
    terminal_flight.topRows(ns).noalias() +=
        dc.middleCols(p.xs(), ns).transpose().lazyProduct(dphi_base);
    terminal_flight.middleRows(nq, ns).noalias() +=
        dc.middleCols(p.xsd(), ns).transpose().lazyProduct(dphi_base);
  } else {
    terminal_early.topRows(2 * ns).noalias() +=
        dc.middleCols(p.xs(), 2 * ns).transpose().lazyProduct(dphi_base);
  }
  pending_forward = false;
  pending_first = first;
  pending_count = count;
  pending_tolerance = tolerance;
  runPhases();
  stats.backward_steps = stats.backward_rhs_evals = 0;
  for (const PhaseIntegration* part : integrations) {
    stats.backward_steps += part->stats.backward_steps;
    stats.backward_rhs_evals += part->stats.backward_rhs_evals;
  }
  stats.backward_seconds = watch.seconds();
  if (AdjointStatus status = phaseStatus(); !status.ok) return status;
  // The costate equation is linear: the parts starting at tau = 0 give lambda(0), alpha's row
  // the sum of their shares (the second part's is in the flight phase's); each phase's moments
  // are those of its own controls, the support phase's from its two parts at their nodes.
  const auto support0 = support_early.costate();
  const auto flight0 = flight.costate();
  lambda0.middleRows(p.xs(), 2 * ns) = support0.topRows(2 * ns);
  lambda0.middleRows(p.xf(), 2 * nq) = flight0.topRows(2 * nq);
  lambda0.row(p.alpha()) = support0.row(2 * ns) + flight0.row(2 * nq);
  // A part's moments at the nodes [k0, k1] into the whole's, in its phase's control rows.
  const int na = p.model->n_actuated;
  auto place = [&](const PhaseIntegration& part, int k0, int k1) {
    const int c0 = part.control0, nodes = k1 - k0 + 1;
    for (int j = 0; j < ncol; ++j) {
      node_moments.block(2 * nv * j + c0, k0, na, nodes) =
          part.node_moments.block(2 * na * j, k0, na, nodes);
      node_moments.block(2 * nv * j + nv + c0, k0, na, nodes) =
          part.node_moments.block(2 * na * j + na, k0, na, nodes);
    }
  };
  place(support_early, 0, meeting_node);
  if (meeting_node < M - 1) place(support_late, meeting_node + 1, M - 1);
  place(flight, 0, M - 1);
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
