// CVODES's right-hand sides of the state, its quadratures and of the costate,
// and the linearisation of the dynamics that the costate's right-hand side and quadratures
// share (core/solver/adjoint_gradient_impl.hpp).
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/problem/bolza_dynamics.hpp"
#include "core/problem/control_nodes.hpp"
#include "core/problem/running_cost.hpp"
#include "core/solver/adjoint_gradient_impl.hpp"

namespace gaitopt {

using sundials::view;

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

int AdjointGradient::Impl::rhs(sunrealtype t, N_Vector yv, N_Vector ydot, void* data) {
  auto* self = static_cast<Impl*>(data);
  if (self->cancelRequested()) return -1;  // unrecoverable: CVODES stops
  const Eigen::Map<Eigen::VectorXd> z = view(yv);
  Eigen::Map<Eigen::VectorXd> f = view(ydot);
  self->controls(t);
  if (!bolzaDynamics(self->p, self->ws, z, self->v, f, nullptr, nullptr) || !f.allFinite()) {
    self->noteDynamicsFailure(t);
    return 1;  // recoverable: CVODES retries with a smaller step
  }
  return 0;
}

// The quadratures (running cost, net work, torque regularisation[, physical penalty]). CVODES
// evaluates them at the corrected state, where rhs has not been called: the phases' dynamics
// are computed here.
int AdjointGradient::Impl::quadrature(sunrealtype t, N_Vector yv, N_Vector qdot, void* data) {
  auto* self = static_cast<Impl*>(data);
  const Eigen::Map<Eigen::VectorXd> z = view(yv);
  self->controls(t);
  if (!phaseDynamics(self->p, self->ws, z, self->v, false)) {
    self->noteDynamicsFailure(t);
    return 1;
  }
  double* q = N_VGetArrayPointer(qdot);
  q[0] = runningCost(self->p, self->opt.cost, self->ws, z, nullptr, nullptr);
  q[1] = netWorkIntegrand(self->p, self->ws, z, nullptr, nullptr);
  q[2] = torqueRegularisation(self->p, self->opt.torque_weight, self->ws, nullptr, nullptr);
  double penalty = 0.0;
  if (self->physical.active() &&
      !self->physical.integrand(self->ws, z, penalty, nullptr, nullptr)) {
    self->noteDynamicsFailure(t);
    return 1;
  }
  if (self->physical.active()) q[3] = penalty;
  return std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]) && std::isfinite(penalty)
             ? 0
             : 1;
}

// Lambda' = -A^T Lambda, minus (df0/dz)^T (running cost and physical penalty) in the
// gradient's column 0. Only the active columns are computed: the others stay zero.
int AdjointGradient::Impl::rhsB(sunrealtype t, N_Vector yv, N_Vector lv, N_Vector ldot,
                                void* data) {
  auto* self = static_cast<Impl*>(data);
  if (self->cancelRequested()) return -1;
  const Eigen::Map<Eigen::VectorXd> z = view(yv);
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
  const Eigen::Map<Eigen::VectorXd> z = view(yv);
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
