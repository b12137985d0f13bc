// CVODES's right-hand sides of one phase's state with its cost integrals and of its costate with
// its quadratures, and the linearisation of the phase's dynamics that the costate's right-hand
// side and quadratures share (core/solver/adjoint_gradient_impl.hpp).
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/problem/bolza_dynamics.hpp"
#include "core/problem/control_nodes.hpp"
#include "core/problem/running_cost.hpp"
#include "core/solver/adjoint_gradient_impl.hpp"

namespace gaitopt {

void PhaseIntegration::expand(const double* y_phase) {
  z_full.segment(row0, rows) = Eigen::Map<const Eigen::VectorXd>(y_phase, rows);
  z_full(alpha_row) = y_phase[rows];
}

bool PhaseIntegration::linearise(double t, const Eigen::VectorXd& z) {
  interpolateControls(*V, tauOf(t), v);
  if (cache_valid && t == cache_t &&
      std::memcmp(z.data(), cache_z.data(), sizeof(double) * nz) == 0)
    return true;
  cache_valid = false;
  if (!bolzaDynamics(p, ws, z, v, f_full, &A, &B, phase)) {
    noteDynamicsFailure(t);
    return false;
  }
  const bool with_cost = first_column == 0;  // only the gradient's column has a source
  if (with_cost) {
    // bolzaDynamics above left the phase's dynamics and their derivatives at (z, v) in ws.
    runningCost(p, opt.cost, ws, z, &df0dz, &df0dv, phase);
    torqueRegularisation(p, opt.torque_weight, ws, &dPdz, &dPdv, phase);
    df0dz += dPdz;
    df0dv += dPdv;
    if (physical.active()) {
      double value = 0.0;
      if (!physical.integrand(ws, z, value, &dPdz, &dPdv, phase)) {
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

bool PhaseIntegration::cancelRequested() {
  if (opt.cancel == nullptr || !opt.cancel->load(std::memory_order_relaxed)) return false;
  cancelled = true;
  return true;
}

void PhaseIntegration::noteDynamicsFailure(double t) {
  if (dynamics_failed) return;
  dynamics_failed = true;
  char buffer[96];
  std::snprintf(buffer, sizeof(buffer), "dynamics failed at tau = %.6g", tauOf(t));
  dynamics_message = buffer;
}

// The phase's rows of the Bolza state's right-hand side and alpha's (zero, eq. 16) and, in the
// entries after them, the phase's shares of the cost integrands (running cost, net work,
// torque regularisation[, physical penalty]) from the same evaluation of its dynamics:
// integrated as part of the state, they cost no evaluation of their own (a CVODES quadrature
// is evaluated at the corrected state, where the right-hand side has not been called, and
// needed the dynamics again: about 40 % of a forward solve). A part integrated backward in tau
// (on sigma = 1 - tau) has dz/dsigma = -dz/dtau, and its integrals over sigma are those over
// tau.
int PhaseIntegration::rhs(sunrealtype t, N_Vector yv, N_Vector ydot, void* data) {
  auto* self = static_cast<PhaseIntegration*>(data);
  if (self->cancelRequested()) return -1;  // unrecoverable: CVODES stops
  const Phases phase = self->phase;
  self->expand(N_VGetArrayPointer(yv));
  const Eigen::VectorXd& z = self->z_full;
  interpolateControls(*self->V, self->tauOf(t), self->v);
  if (!bolzaDynamics(self->p, self->ws, z, self->v, self->f_full, nullptr, nullptr, phase)) {
    self->noteDynamicsFailure(t);
    return 1;  // recoverable: CVODES retries with a smaller step
  }
  const int rows = self->rows;
  double* out = N_VGetArrayPointer(ydot);
  Eigen::Map<Eigen::VectorXd> dz(out, rows);
  dz = self->f_full.segment(self->row0, rows);
  if (self->reversed) dz = -dz;
  out[rows] = 0.0;
  double* q = out + rows + 1;
  q[0] = runningCost(self->p, self->opt.cost, self->ws, z, nullptr, nullptr, phase);
  q[1] = netWorkIntegrand(self->p, self->ws, z, nullptr, nullptr, phase);
  q[2] = torqueRegularisation(self->p, self->opt.torque_weight, self->ws, nullptr, nullptr, phase);
  if (self->physical.active() &&
      !self->physical.integrand(self->ws, z, q[3], nullptr, nullptr, phase)) {
    self->noteDynamicsFailure(t);
    return 1;
  }
  for (int i = 0; i < self->n_integrals; ++i)
    if (!std::isfinite(q[i])) return 1;
  return 0;
}

// CVODES's error weights, 1 / (rtol |y_i| + atol) (the integrals' own rtol and atol on them:
// AdjointOptions::integral_tolerance), scaled by sqrt(n / n_state) on the state and
// by sqrt(n / n_integrals) on the cost integrals (n the length of y, n_state = rows + 1 the
// phase's rows and alpha's): the error test is one RMS over y, which these make
// sqrt(e_z^2 + e_q^2), e_z and e_q the RMS errors of the state alone and of the integrals
// alone. Each part is held as tightly as in CVODES's own test of a state with quadratures,
// max(e_z, e_q) <= 1, or more (by at most sqrt(2)).
int PhaseIntegration::errorWeights(N_Vector yv, N_Vector ewt, void* data) {
  auto* self = static_cast<PhaseIntegration*>(data);
  const long n = N_VGetLength(yv);
  const int n_state = self->rows + 1;
  const double* y = N_VGetArrayPointer(yv);
  double* w = N_VGetArrayPointer(ewt);
  const double state_scale = std::sqrt(static_cast<double>(n) / n_state);
  const double integral_scale = std::sqrt(static_cast<double>(n) / self->n_integrals);
  for (long i = 0; i < n; ++i)
    w[i] = i < n_state
               ? state_scale / (self->forward_rtol * std::abs(y[i]) + self->forward_atol)
               : integral_scale / (self->integral_rtol * std::abs(y[i]) + self->integral_atol);
  return 0;
}

// Lambda' = -A^T Lambda, minus (df0/dz)^T (running cost and physical penalty) in the
// gradient's column 0, on the phase's rows and alpha's (the last row of the backward state):
// the phase's rows of A are nonzero only in its own columns and alpha's, and alpha's row of A
// is zero. Only the active columns are computed: the others stay zero. The phase's block of A
// is [0, T I; T D_x, T D_xd] (eq. 35, n coordinates) and the joint rows of D are zero, the
// joints being double integrators of their controls: A^T Lambda needs only D's rows of the
// unactuated coordinates (the base's, the last ones), 1 to 6 of them. Backward in tau the
// dynamics change sign, and with them A's terms (not the source's).
int PhaseIntegration::rhsB(sunrealtype t, N_Vector yv, N_Vector lv, N_Vector ldot, void* data) {
  auto* self = static_cast<PhaseIntegration*>(data);
  if (self->cancelRequested()) return -1;
  self->expand(N_VGetArrayPointer(yv));
  if (!self->linearise(t, self->z_full)) return 1;
  const int nr = self->rows, r0 = self->row0, alpha = self->alpha_row;
  const int n = nr / 2, na = self->na, nu = n - na;
  const Eigen::Map<const Eigen::MatrixXd> lambda(N_VGetArrayPointer(lv), nr + 1, self->ncol);
  Eigen::Map<Eigen::MatrixXd> out(N_VGetArrayPointer(ldot), nr + 1, self->ncol);
  const int first = self->first_column, count = self->column_count;
  const Eigen::MatrixXd& A = self->A;
  const double T = A(r0, r0 + n);
  const auto lambda_base = lambda.block(n + na, first, nu, count);
  out.setZero();
  out.block(0, first, n, count).noalias() =
      -A.block(r0 + n + na, r0, nu, n).transpose().lazyProduct(lambda_base);
  out.block(n, first, n, count).noalias() =
      -T * lambda.block(0, first, n, count) -
      A.block(r0 + n + na, r0 + n, nu, n).transpose().lazyProduct(lambda_base);
  // A row of `out` is strided: a general product into it would go through a heap temporary.
  out.block(nr, first, 1, count).noalias() =
      -A.block(r0, alpha, nr, 1).transpose().lazyProduct(lambda.block(0, first, nr, count));
  if (self->reversed) out.middleCols(first, count) = -out.middleCols(first, count);
  if (first == 0) {
    out.col(0).head(nr) -= self->df0dz.segment(r0, nr);
    out(nr, 0) -= self->df0dz(alpha);
  }
  return 0;
}

// The quadratures of eq. 34 per column j, as two smooth moments of g_j = B^T lambda_j
// (+ df0/dv in the gradient's column) on the phase's controls (B's other columns are zero):
// qB = (int_tau^1 g dtau, int_tau^1 g tau dtau), 2 na values per column (CVODES integrates
// qB' = -(integrand) backward from qB(1) = 0). Their values at the nodes give each hat
// function's integral exactly; integrating g h_k itself would put a kink at every node into
// the error test and its step count would grow with M. The phase's block of B is
// [0; T D_u] (eq. 40) with D_u's joint rows the identity, so g = T lambda_xd's joint rows plus
// D_u's base rows against lambda_xd's base rows. Backward in tau B's terms change sign, and the
// moments are still those in tau.
int PhaseIntegration::quadratureB(sunrealtype t, N_Vector yv, N_Vector lv, N_Vector qdot,
                                  void* data) {
  auto* self = static_cast<PhaseIntegration*>(data);
  self->expand(N_VGetArrayPointer(yv));
  if (!self->linearise(t, self->z_full)) return 1;
  const int nr = self->rows, r0 = self->row0, c0 = self->control0, na = self->na;
  const int n = nr / 2, nu = n - na;
  const Eigen::Map<const Eigen::MatrixXd> lambda(N_VGetArrayPointer(lv), nr + 1, self->ncol);
  Eigen::Map<Eigen::MatrixXd> Q(N_VGetArrayPointer(qdot), 2 * na, self->ncol);
  const double T = self->B(r0 + n, c0);
  const auto B_base = self->B.block(r0 + n + na, c0, nu, na);
  Q.setZero();
  for (int j = self->first_column; j < self->first_column + self->column_count; ++j) {
    self->gv = T * lambda.col(j).segment(n, na);
    self->gv.noalias() += B_base.transpose() * lambda.col(j).segment(n + na, nu);
    if (self->reversed) self->gv = -self->gv;
    if (j == 0) self->gv += self->df0dv.segment(c0, na);
    Q.col(j).head(na) = -self->gv;
    Q.col(j).tail(na) = -self->tauOf(t) * self->gv;
  }
  return 0;
}

void PhaseIntegration::errorHandler(int /*code*/, const char* module, const char* function,
                                    char* msg, void* data) {
  auto* self = static_cast<PhaseIntegration*>(data);
  self->cvodes_message = std::string(module) + "::" + function + ": " + msg;
}

}  // namespace gaitopt
