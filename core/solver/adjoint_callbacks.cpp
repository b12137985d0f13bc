// CVODES's right-hand sides of the state with its cost integrals and of the costate with its
// quadratures, and the linearisation of the dynamics that the costate's right-hand side and
// quadratures share (core/solver/adjoint_gradient_impl.hpp).
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/problem/bolza_dynamics.hpp"
#include "core/problem/control_nodes.hpp"
#include "core/problem/running_cost.hpp"
#include "core/solver/adjoint_gradient_impl.hpp"

namespace gaitopt {

void AdjointGradient::Impl::controls(double t) { interpolateControls(V, t, v); }

bool AdjointGradient::Impl::linearise(double t, const Eigen::Map<Eigen::VectorXd>& z) {
  controls(t);
  if (cache_valid && t == cache_t &&
      std::memcmp(z.data(), cache_z.data(), sizeof(double) * nz) == 0)
    return true;
  cache_valid = false;
  if (!bolzaDynamics(p, ws, z, v, f_scratch, &A, &B)) {
    noteDynamicsFailure(t);
    return false;
  }
  const bool with_cost = first_column == 0;  // only the gradient's column has a source
  if (with_cost) {
    // bolzaDynamics above left both phases' dynamics and their derivatives at (z, v) in ws.
    runningCost(p, opt.cost, ws, z, &df0dz, &df0dv);
    torqueRegularisation(p, opt.torque_weight, ws, &dPdz, &dPdv);
    df0dz += dPdz;
    df0dv += dPdv;
    if (physical.active()) {
      double value = 0.0;
      if (!physical.integrand(ws, z, value, &dPdz, &dPdv)) {
        noteDynamicsFailure(t);
        return false;
      }
      df0dz += dPdz;
      df0dv += dPdv;
    }
  }
  if (!A.allFinite() || !B.allFinite() ||
      (with_cost && (!df0dz.allFinite() || !df0dv.allFinite()))) {
    noteDynamicsFailure(t);
    return false;
  }
  cache_t = t;
  cache_z = z;
  cache_valid = true;
  return true;
}

bool AdjointGradient::Impl::cancelRequested() {
  if (opt.cancel == nullptr || !opt.cancel->load(std::memory_order_relaxed)) return false;
  cancelled = true;
  return true;
}

void AdjointGradient::Impl::noteDynamicsFailure(double t) {
  if (dynamics_failed) return;
  dynamics_failed = true;
  char buffer[96];
  std::snprintf(buffer, sizeof(buffer), "dynamics failed at tau = %.6g", t);
  dynamics_message = buffer;
}

// The Bolza state's right-hand side and, in the entries after it, the integrands of the cost
// (running cost, net work, torque regularisation[, physical penalty]) from the same evaluation
// of the phases' dynamics: integrated as part of the state, they cost no evaluation of their
// own (a CVODES quadrature is evaluated at the corrected state, where the right-hand side has
// not been called, and needed the dynamics again: about 40 % of a forward solve).
int AdjointGradient::Impl::rhs(sunrealtype t, N_Vector yv, N_Vector ydot, void* data) {
  auto* self = static_cast<Impl*>(data);
  if (self->cancelRequested()) return -1;  // unrecoverable: CVODES stops
  const int nz = self->nz;
  const Eigen::Map<Eigen::VectorXd> z(N_VGetArrayPointer(yv), nz);
  double* out = N_VGetArrayPointer(ydot);
  Eigen::Map<Eigen::VectorXd> f(out, nz);
  self->controls(t);
  if (!bolzaDynamics(self->p, self->ws, z, self->v, f, nullptr, nullptr) || !f.allFinite()) {
    self->noteDynamicsFailure(t);
    return 1;  // recoverable: CVODES retries with a smaller step
  }
  // bolzaDynamics left both phases' dynamics at (z, v) in ws.
  double* q = out + nz;
  q[0] = runningCost(self->p, self->opt.cost, self->ws, z, nullptr, nullptr);
  q[1] = netWorkIntegrand(self->p, self->ws, z, nullptr, nullptr);
  q[2] = torqueRegularisation(self->p, self->opt.torque_weight, self->ws, nullptr, nullptr);
  if (self->physical.active() && !self->physical.integrand(self->ws, z, q[3], nullptr, nullptr)) {
    self->noteDynamicsFailure(t);
    return 1;
  }
  for (int i = 0; i < self->n_integrals; ++i)
    if (!std::isfinite(q[i])) return 1;
  return 0;
}

// CVODES's error weights, 1 / (rtol |y_i| + atol), scaled by sqrt(n / nz) on the state and by
// sqrt(n / n_integrals) on the cost integrals (n = nz + n_integrals): the error test is one RMS
// over y, which these make sqrt(e_z^2 + e_q^2), e_z and e_q the RMS errors of the state alone
// and of the integrals alone. Each part is held as tightly as in CVODES's own test of a state
// with quadratures, max(e_z, e_q) <= 1, or more (by at most sqrt(2)).
int AdjointGradient::Impl::errorWeights(N_Vector yv, N_Vector ewt, void* data) {
  auto* self = static_cast<Impl*>(data);
  const long n = N_VGetLength(yv);
  const double* y = N_VGetArrayPointer(yv);
  double* w = N_VGetArrayPointer(ewt);
  const double state_scale = std::sqrt(static_cast<double>(n) / self->nz);
  const double integral_scale = std::sqrt(static_cast<double>(n) / self->n_integrals);
  for (long i = 0; i < n; ++i)
    w[i] = (i < self->nz ? state_scale : integral_scale) /
           (self->forward_rtol * std::abs(y[i]) + self->forward_atol);
  return 0;
}

// Lambda' = -A^T Lambda, minus (df0/dz)^T (running cost and physical penalty) in the
// gradient's column 0. Only the active columns are computed: the others stay zero.
int AdjointGradient::Impl::rhsB(sunrealtype t, N_Vector yv, N_Vector lv, N_Vector ldot,
                                void* data) {
  auto* self = static_cast<Impl*>(data);
  if (self->cancelRequested()) return -1;
  const Eigen::Map<Eigen::VectorXd> z(N_VGetArrayPointer(yv), self->nz);  // y's state part
  const Eigen::Map<const Eigen::MatrixXd> lambda(N_VGetArrayPointer(lv), self->nz, self->ncol);
  Eigen::Map<Eigen::MatrixXd> out(N_VGetArrayPointer(ldot), self->nz, self->ncol);
  if (!self->linearise(t, z)) return 1;
  const int first = self->first_column, count = self->column_count;
  out.setZero();
  out.middleCols(first, count).noalias() = -self->A.transpose() * lambda.middleCols(first, count);
  if (first == 0) out.col(0) -= self->df0dz;
  return 0;
}

// The quadratures of eq. 34 per column j, as two smooth moments of g_j = B^T lambda_j
// (+ df0/dv in the gradient's column): qB = (int_tau^1 g dtau, int_tau^1 g tau dtau), 2 nv
// values per column (CVODES integrates qB' = -(integrand) backward from qB(1) = 0). Their
// values at the nodes give each hat function's integral exactly; integrating g h_k itself
// would put a kink at every node into the error test and its step count would grow with M.
int AdjointGradient::Impl::quadratureB(sunrealtype t, N_Vector yv, N_Vector lv, N_Vector qdot,
                                       void* data) {
  auto* self = static_cast<Impl*>(data);
  const Eigen::Map<Eigen::VectorXd> z(N_VGetArrayPointer(yv), self->nz);
  const Eigen::Map<const Eigen::MatrixXd> lambda(N_VGetArrayPointer(lv), self->nz, self->ncol);
  if (!self->linearise(t, z)) return 1;
  const int nv = self->nv;
  Eigen::Map<Eigen::MatrixXd> Q(N_VGetArrayPointer(qdot), 2 * nv, self->ncol);
  Q.setZero();
  for (int j = self->first_column; j < self->first_column + self->column_count; ++j) {
    self->gv.noalias() = self->B.transpose() * lambda.col(j);
    if (j == 0) self->gv += self->df0dv;
    Q.col(j).head(nv) = -self->gv;
    Q.col(j).tail(nv) = -t * self->gv;
  }
  return 0;
}

void AdjointGradient::Impl::errorHandler(int /*code*/, const char* module, const char* function,
                                         char* msg, void* data) {
  auto* self = static_cast<Impl*>(data);
  self->cvodes_message = std::string(module) + "::" + function + ": " + msg;
}

}  // namespace gaitopt
