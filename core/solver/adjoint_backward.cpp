// The backward solve of the adjoint method: the matrix costate (the gradient's column and one
// per take-off residual row) from tau = 1 to 0 with CVODES's adjoint module, the moments of its
// quadratures at the control nodes, and from them the gradient (eq. 33-34) and the take-off
// Jacobian (core/solver/adjoint_gradient_impl.hpp).
#include <algorithm>
#include <cmath>

#include "core/solver/adjoint_gradient_impl.hpp"
#include "core/solver/stopwatch.hpp"

namespace gaitopt {

using sundials::view;

AdjointStatus AdjointGradient::Impl::backward(int first, int count, double tolerance) {
  const Stopwatch watch;
  first_column = first;
  column_count = count;
  // Lambda(1): dphi/dz1 for the gradient (the penalty of eq. 20), dc_i/dz1 for row i of c.
  Eigen::Map<Eigen::MatrixXd> lambda1(N_VGetArrayPointer(yB.get()), nz, ncol);
  lambda1.setZero();
  if (first == 0) lambda1.col(0).noalias() = dc.transpose() * (2.0 * opt.penalty_weight * c);
  for (int j = std::max(first, 1); j < first + count; ++j)
    lambda1.col(j) = dc.row(j - 1).transpose();
  view(qB.get()).setZero();
  if (!backward_ready) {
    // Adams with fixed-point iteration: the costate equation is linear and no stiffer than the
    // state's, and it needs no Newton matrix of the (nz x 15)-long stacked costate.
    GAITOPT_CV(CVodeCreateB(mem.get(), CV_ADAMS, &which));
    GAITOPT_CV(CVodeInitB(mem.get(), which, &Impl::rhsB, 1.0, yB.get()));
    GAITOPT_CV(CVodeSetUserDataB(mem.get(), which, this));
    GAITOPT_CV(
        CVodeSetErrHandlerFn(CVodeGetAdjCVodeBmem(mem.get(), which), &Impl::errorHandler, this));
    GAITOPT_CV(CVodeSetMaxNumStepsB(mem.get(), which, opt.max_steps));
    GAITOPT_CV(CVodeSetNonlinearSolverB(mem.get(), which, nlsB.get()));
    GAITOPT_CV(CVodeQuadInitB(mem.get(), which, &Impl::quadratureB, qB.get()));
    GAITOPT_CV(CVodeSetQuadErrConB(mem.get(), which, SUNTRUE));
    backward_ready = true;
  } else {
    GAITOPT_CV(CVodeReInitB(mem.get(), which, 1.0, yB.get()));
    GAITOPT_CV(CVodeQuadReInitB(mem.get(), which, qB.get()));
  }
  // The inactive columns stay exactly zero but count in CVODES's RMS norms: scaling the
  // tolerances by sqrt(count / columns) makes the error test on the active ones exactly that
  // of a solve of those alone at `tolerance` (atol in the options' ratio to rtol).
  const double rtol = tolerance * std::sqrt(static_cast<double>(count) / ncol);
  if (rtol != backward_tolerance) {
    const double atol = rtol * opt.atol_adjoint / opt.rtol_adjoint;
    GAITOPT_CV(CVodeSStolerancesB(mem.get(), which, rtol, atol));
    GAITOPT_CV(CVodeQuadSStolerancesB(mem.get(), which, rtol, atol));
    backward_tolerance = rtol;
  }
  cache_valid = false;
  // Through the nodes from the last to the first, the moments read at each by CVODES's
  // interpolation (CV_NORMAL: the step sequence is that of one call to tau = 0).
  node_moments.col(M - 1).setZero();
  sunrealtype t = 0.0;
  for (int k = M - 2; k >= 0; --k) {
    const int flag = CVodeB(mem.get(), static_cast<double>(k) / (M - 1), CV_NORMAL);
    if (flag < 0) return failure("backward (costate) solve failed", flag);
    GAITOPT_CV(CVodeGetQuadB(mem.get(), which, &t, qB.get()));
    node_moments.col(k) = view(qB.get());
  }
  GAITOPT_CV(CVodeGetB(mem.get(), which, &t, yB.get()));
  void* memB = CVodeGetAdjCVodeBmem(mem.get(), which);
  CVodeGetNumSteps(memB, &stats.backward_steps);
  CVodeGetNumRhsEvals(memB, &stats.backward_rhs_evals);
  stats.backward_seconds = watch.seconds();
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
  const Eigen::Map<const Eigen::MatrixXd> lambda0(N_VGetArrayPointer(yB.get()), nz, ncol);
  grad_z0p.resize(p.nz0());
  grad_V.resize(M, nv);
  grad_z0p.noalias() = D.transpose() * lambda0.col(0);  // eq. 33
  hatIntegrals(0, grad_V);                              // eq. 34
  if (!grad_z0p.allFinite() || !grad_V.allFinite()) return failure("non-finite gradient", 0);
  return {};
}

AdjointStatus AdjointGradient::Impl::jacobianFromColumns(Eigen::MatrixXd& dc_dz0p,
                                                         Eigen::MatrixXd& dc_dV) {
  const Eigen::Map<const Eigen::MatrixXd> lambda0(N_VGetArrayPointer(yB.get()), nz, ncol);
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
