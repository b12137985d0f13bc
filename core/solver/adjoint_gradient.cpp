#include "core/solver/adjoint_gradient.hpp"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "core/problem/bolza_dynamics.hpp"
#include "core/problem/landing_state.hpp"
#include "core/problem/physical_penalty.hpp"
#include "core/problem/problem_workspace.hpp"
#include "core/problem/takeoff_continuity.hpp"

namespace gaitopt {

namespace {

Eigen::Map<Eigen::VectorXd> view(N_Vector v) {
  return {N_VGetArrayPointer(v), static_cast<Eigen::Index>(N_VGetLength(v))};
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string flagName(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  std::string s = name != nullptr ? name : "unknown flag";
  std::free(name);
  return s;
}

}  // namespace

struct AdjointGradient::Impl {
  Impl(const GaitProblem& problem, int nodes, const AdjointOptions& options)
      : p(problem),
        ws(p),
        opt(options),
        physical(p, options.physical),
        M(nodes),
        nz(p.nz),
        nv(p.nv()),
        nc(2 * p.nq),
        ncol(1 + nc),
        V(Eigen::MatrixXd::Zero(nodes, p.nv())),
        v(Eigen::VectorXd::Zero(p.nv())),
        gv(Eigen::VectorXd::Zero(p.nv())),
        f_scratch(Eigen::VectorXd::Zero(p.nz)),
        A(Eigen::MatrixXd::Zero(p.nz, p.nz)),
        B(Eigen::MatrixXd::Zero(p.nz, p.nv())),
        df0dz(Eigen::VectorXd::Zero(p.nz)),
        df0dv(Eigen::VectorXd::Zero(p.nv())),
        dPdz(Eigen::VectorXd::Zero(p.nz)),
        dPdv(Eigen::VectorXd::Zero(p.nv())),
        cache_z(Eigen::VectorXd::Zero(p.nz)),
        z0(Eigen::VectorXd::Zero(p.nz)),
        z1(Eigen::VectorXd::Zero(p.nz)),
        D(Eigen::MatrixXd::Zero(p.nz, p.nz0())),
        c(Eigen::VectorXd::Zero(2 * p.nq)),
        dc(Eigen::MatrixXd::Zero(2 * p.nq, p.nz)),
        node_moments(Eigen::MatrixXd::Zero(2 * p.nv() * ncol, nodes)),
        mass(Eigen::MatrixXd::Zero(nodes, nodes)),
        scratch_V(Eigen::MatrixXd::Zero(nodes, p.nv())) {
    // Mass matrix of the hat functions on the uniform grid (for the torque-squared term).
    const double h = 1.0 / (M - 1);
    for (int k = 0; k + 1 < M; ++k) {
      mass(k, k) += h / 3.0;
      mass(k + 1, k + 1) += h / 3.0;
      mass(k, k + 1) += h / 6.0;
      mass(k + 1, k) += h / 6.0;
    }
    SUNContext context = nullptr;
    if (SUNContext_Create(nullptr, &context) != 0)
      throw std::runtime_error("AdjointGradient: SUNContext_Create failed");
    ctx = context;
    y = N_VNew_Serial(nz, ctx);
    // (running cost, net work[, physical penalty]): the third only when a condition is on, so
    // that the error test, an RMS over the quadratures, is unchanged without it.
    q = N_VNew_Serial(physical.active() ? 3 : 2, ctx);
    yB = N_VNew_Serial(static_cast<sunindextype>(nz) * ncol, ctx);
    qB = N_VNew_Serial(static_cast<sunindextype>(2) * nv * ncol, ctx);
    J = SUNDenseMatrix(nz, nz, ctx);
    if (y == nullptr || q == nullptr || yB == nullptr || qB == nullptr || J == nullptr)
      throw std::runtime_error("AdjointGradient: SUNDIALS allocation failed");
    view(y).setZero();
    view(q).setZero();
    view(yB).setZero();
    view(qB).setZero();
    ls = SUNLinSol_Dense(y, J, ctx);
    nlsB = SUNNonlinSol_FixedPoint(yB, 0, ctx);
    mem = CVodeCreate(CV_BDF, ctx);
    if (ls == nullptr || nlsB == nullptr || mem == nullptr)
      throw std::runtime_error("AdjointGradient: SUNDIALS allocation failed");
  }

  ~Impl() {
    if (mem != nullptr) CVodeFree(&mem);  // also frees the adjoint and backward memory
    if (ls != nullptr) SUNLinSolFree(ls);
    if (nlsB != nullptr) SUNNonlinSolFree(nlsB);
    if (J != nullptr) SUNMatDestroy(J);
    for (N_Vector vec : {y, q, yB, qB})
      if (vec != nullptr) N_VDestroy(vec);
    if (ctx != nullptr) SUNContext_Free(&ctx);
  }

  // v(tau) into `v`; the interval k and the weight w of node k + 1 (1 - w of node k).
  void controls(double t, int& k, double& w) {
    const double s = std::clamp(t, 0.0, 1.0) * (M - 1);
    k = std::min(static_cast<int>(s), M - 2);
    w = s - k;
    v = (1.0 - w) * V.row(k).transpose() + w * V.row(k + 1).transpose();
  }

  // A = df/dz, B = df/dv and, when the gradient's column is integrated, df0/dz, df0/dv at
  // (tau, z), reused while (tau, z) is unchanged (CVODES calls the costate and the quadrature
  // at the same point). df0 is the running cost's plus the physical penalty's.
  bool linearise(double t, const Eigen::Map<Eigen::VectorXd>& z, int& k, double& w) {
    controls(t, k, w);
    if (cache_valid && t == cache_t &&
        std::memcmp(z.data(), cache_z.data(), sizeof(double) * nz) == 0)
      return true;
    cache_valid = false;
    if (!bolzaDynamics(p, ws, z, v, f_scratch, &A, &B)) {
      noteDynamicsFailure(t);
      return false;
    }
    const bool with_cost = first_column == 0;  // only the gradient's column has a source
    if (with_cost) runningCost(p, opt.cost, z, v, &df0dz, &df0dv);
    if (with_cost && physical.active()) {
      // bolzaDynamics above left the support dynamics and their derivatives at (z, v) in ws.
      double value = 0.0;
      if (!physical.integrand(ws, z, v, true, value, &dPdz, &dPdv)) {
        noteDynamicsFailure(t);
        return false;
      }
      df0dz += dPdz;
      df0dv += dPdv;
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

  bool cancelRequested() {
    if (opt.cancel == nullptr || !opt.cancel->load(std::memory_order_relaxed)) return false;
    cancelled = true;
    return true;
  }

  void noteDynamicsFailure(double t) {
    if (dynamics_failed) return;
    dynamics_failed = true;
    char buffer[96];
    std::snprintf(buffer, sizeof(buffer), "dynamics failed at tau = %.6g", t);
    dynamics_message = buffer;
  }

  // ---- CVODES callbacks (no allocation: everything lives in Impl) ----
  static int rhs(sunrealtype t, N_Vector yv, N_Vector ydot, void* data) {
    auto* self = static_cast<Impl*>(data);
    if (self->cancelRequested()) return -1;  // unrecoverable: CVODES stops
    const Eigen::Map<Eigen::VectorXd> z = view(yv);
    Eigen::Map<Eigen::VectorXd> f = view(ydot);
    int k = 0;
    double w = 0.0;
    self->controls(t, k, w);
    if (!bolzaDynamics(self->p, self->ws, z, self->v, f, nullptr, nullptr) || !f.allFinite()) {
      self->noteDynamicsFailure(t);
      return 1;  // recoverable: CVODES retries with a smaller step
    }
    return 0;
  }

  static int quadrature(sunrealtype t, N_Vector yv, N_Vector qdot, void* data) {
    auto* self = static_cast<Impl*>(data);
    const Eigen::Map<Eigen::VectorXd> z = view(yv);
    int k = 0;
    double w = 0.0;
    self->controls(t, k, w);
    const double cost = runningCost(self->p, self->opt.cost, z, self->v, nullptr, nullptr);
    const double f0 = netWorkIntegrand(self->p, z, self->v, nullptr, nullptr);
    // CVODES evaluates the quadrature at the corrected state, where rhs has not been called:
    // the penalty computes its ground force itself.
    double penalty = 0.0;
    if (self->physical.active() &&
        !self->physical.integrand(self->ws, z, self->v, false, penalty, nullptr, nullptr)) {
      self->noteDynamicsFailure(t);
      return 1;
    }
    N_VGetArrayPointer(qdot)[0] = cost;
    N_VGetArrayPointer(qdot)[1] = f0;
    if (self->physical.active()) N_VGetArrayPointer(qdot)[2] = penalty;
    return std::isfinite(cost) && std::isfinite(f0) && std::isfinite(penalty) ? 0 : 1;
  }

  static int jacobian(sunrealtype t, N_Vector yv, N_Vector /*fy*/, SUNMatrix Jm, void* data,
                      N_Vector /*tmp1*/, N_Vector /*tmp2*/, N_Vector /*tmp3*/) {
    auto* self = static_cast<Impl*>(data);
    const Eigen::Map<Eigen::VectorXd> z = view(yv);
    int k = 0;
    double w = 0.0;
    self->controls(t, k, w);
    if (!bolzaDynamics(self->p, self->ws, z, self->v, self->f_scratch, &self->A, nullptr) ||
        !self->A.allFinite()) {
      self->noteDynamicsFailure(t);
      return 1;
    }
    Eigen::Map<Eigen::MatrixXd>(SUNDenseMatrix_Data(Jm), self->nz, self->nz) = self->A;
    return 0;
  }

  // Lambda' = -A^T Lambda, minus (df0/dz)^T (running cost and physical penalty) in the
  // gradient's column 0. Only the active columns are computed: the others stay zero.
  static int rhsB(sunrealtype t, N_Vector yv, N_Vector lv, N_Vector ldot, void* data) {
    auto* self = static_cast<Impl*>(data);
    if (self->cancelRequested()) return -1;
    const Eigen::Map<Eigen::VectorXd> z = view(yv);
    const Eigen::Map<const Eigen::MatrixXd> lambda(N_VGetArrayPointer(lv), self->nz, self->ncol);
    Eigen::Map<Eigen::MatrixXd> out(N_VGetArrayPointer(ldot), self->nz, self->ncol);
    int k = 0;
    double w = 0.0;
    if (!self->linearise(t, z, k, w)) return 1;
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
  static int quadratureB(sunrealtype t, N_Vector yv, N_Vector lv, N_Vector qdot, void* data) {
    auto* self = static_cast<Impl*>(data);
    const Eigen::Map<Eigen::VectorXd> z = view(yv);
    const Eigen::Map<const Eigen::MatrixXd> lambda(N_VGetArrayPointer(lv), self->nz, self->ncol);
    int k = 0;
    double w = 0.0;
    if (!self->linearise(t, z, k, w)) return 1;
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

  static void errorHandler(int /*code*/, const char* module, const char* function, char* msg,
                           void* data) {
    auto* self = static_cast<Impl*>(data);
    self->cvodes_message = std::string(module) + "::" + function + ": " + msg;
  }

  AdjointStatus failure(const std::string& what, int flag) {
    AdjointStatus status;
    status.ok = false;
    status.cancelled = cancelled;
    status.message = cancelled ? "cancelled" : what;
    if (cancelled) return status;
    if (flag != 0) status.message += ": " + flagName(flag);
    if (dynamics_failed) status.message += " (" + dynamics_message + ")";
    if (!cvodes_message.empty()) status.message += " [" + cvodes_message + "]";
    return status;
  }

  AdjointStatus forward(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                        const Eigen::Ref<const Eigen::MatrixXd>& controlsV, ObjectiveValue& value,
                        bool gradient);
  // The costates of the columns [first, first + count) after a forward solve with its
  // derivatives: column 0 is the gradient of J (lambda(1) = dphi/dz1, the running cost and the
  // regularisation included), column 1 + i the take-off residual's row i (lambda(1) =
  // dc_i/dz1, nothing else). Their value at tau = 0 lands in yB, the quadratures in qB.
  AdjointStatus backward(int first, int count, double tolerance);
  // Column j's integrals of g_j h_k for every node k (eq. 34) into `node_integrals` (M x nv),
  // from the moments at the nodes.
  void hatIntegrals(int column, Eigen::Ref<Eigen::MatrixXd> node_integrals) const;
  // After backward(): dJ/dz0' (eq. 33) and dJ/dV (eq. 34) from column 0, and dc/dz0' and dc/dV
  // (V's entries column-major) from columns 1..nc.
  AdjointStatus gradientFromColumn0(const Eigen::Ref<const Eigen::MatrixXd>& controlsV,
                                    Eigen::VectorXd& grad_z0p, Eigen::MatrixXd& grad_V);
  AdjointStatus jacobianFromColumns(Eigen::MatrixXd& dc_dz0p, Eigen::MatrixXd& dc_dV);
  double backward_tolerance = 0.0;  // rtol the backward problem is set to

  GaitProblem p;
  ProblemWorkspace ws;
  AdjointOptions opt;
  PhysicalPenalty physical;  // the penalty of AdjointOptions::physical
  int M, nz, nv, nc;
  // The backward problem's ncol = 1 + nc columns: the gradient's costate and one per row of c,
  // so that one backward solve gives the gradient, the take-off Jacobian or both, each
  // linearisation A, B of the dynamics shared by all of them; [first_column, + column_count)
  // are integrated, the others stay zero.
  int ncol;
  AdjointStats stats;
  int first_column = 0, column_count = 1;

  Eigen::MatrixXd V;  // the controls of the current solve (M x nv)
  Eigen::VectorXd v, gv;
  Eigen::VectorXd f_scratch;  // the f that bolzaDynamics writes when its Jacobians are wanted
  Eigen::MatrixXd A, B;
  Eigen::VectorXd df0dz, df0dv;
  Eigen::VectorXd dPdz, dPdv;  // the physical penalty's share of them
  bool cache_valid = false;
  double cache_t = 0.0;
  Eigen::VectorXd cache_z;
  Eigen::VectorXd z0, z1;
  Eigen::MatrixXd D;  // dz0/dz0'
  Eigen::VectorXd c;
  Eigen::MatrixXd dc;
  Eigen::MatrixXd node_moments;  // qB at node k in column k (2 nv ncol x M)
  Eigen::MatrixXd mass;
  Eigen::MatrixXd scratch_V;  // M x nv

  bool cancelled = false;
  bool dynamics_failed = false;
  std::string dynamics_message, cvodes_message;

  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr, q = nullptr, yB = nullptr, qB = nullptr;
  SUNMatrix J = nullptr;
  SUNLinearSolver ls = nullptr;
  SUNNonlinearSolver nlsB = nullptr;
  int which = -1;
  bool forward_ready = false, backward_ready = false;
};

#define GAITOPT_CV(call)                                   \
  do {                                                     \
    const int flag_ = (call);                              \
    if (flag_ < 0) return failure(#call " failed", flag_); \
  } while (0)

AdjointStatus AdjointGradient::Impl::forward(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                                             const Eigen::Ref<const Eigen::MatrixXd>& controlsV,
                                             ObjectiveValue& value, bool gradient) {
  const auto start = std::chrono::steady_clock::now();
  dynamics_failed = false;
  cancelled = false;
  dynamics_message.clear();
  cvodes_message.clear();
  cache_valid = false;
  stats = AdjointStats{};
  if (z0p.size() != p.nz0()) return failure("z0' has the wrong size", 0);
  if (controlsV.rows() != M || controlsV.cols() != nv)
    return failure("the control matrix V has the wrong shape", 0);
  if (!z0p.allFinite() || !controlsV.allFinite()) return failure("non-finite z0' or V", 0);
  V = controlsV;
  if (!landingState(p, ws, z0p, z0, gradient ? &D : nullptr) || !z0.allFinite())
    return failure("the landing state (eq. 22-25) failed", 0);

  view(y) = z0;
  view(q).setZero();
  if (!forward_ready) {
    GAITOPT_CV(CVodeInit(mem, &Impl::rhs, 0.0, y));
    GAITOPT_CV(CVodeSetUserData(mem, this));
    GAITOPT_CV(CVodeSetErrHandlerFn(mem, &Impl::errorHandler, this));
    GAITOPT_CV(CVodeSStolerances(mem, opt.rtol, opt.atol));
    GAITOPT_CV(CVodeSetMaxNumSteps(mem, opt.max_steps));
    GAITOPT_CV(CVodeSetLinearSolver(mem, ls, J));
    GAITOPT_CV(CVodeSetJacFn(mem, &Impl::jacobian));
    GAITOPT_CV(CVodeQuadInit(mem, &Impl::quadrature, q));
    GAITOPT_CV(CVodeQuadSStolerances(mem, opt.rtol, opt.atol));
    GAITOPT_CV(CVodeSetQuadErrCon(mem, SUNTRUE));
    GAITOPT_CV(CVodeAdjInit(mem, opt.checkpoint_steps, CV_HERMITE));
    forward_ready = true;
  } else {
    GAITOPT_CV(CVodeReInit(mem, 0.0, y));
    GAITOPT_CV(CVodeQuadReInit(mem, q));
    GAITOPT_CV(CVodeAdjReInit(mem));
  }

  // One integration over [0, 1], the kinks of v at the nodes left to the step-size control.
  // (Stopping at the nodes with CVodeSetStopTime and several CVodeF calls made the following
  // CVodeB crash in SUNDIALS 6.4.1's checkpoint lookup; the gradient check passes without it.)
  GAITOPT_CV(CVodeSetStopTime(mem, 1.0));
  sunrealtype t = 0.0;
  int checkpoints = 0;
  const int flag = CVodeF(mem, 1.0, y, &t, CV_NORMAL, &checkpoints);
  if (flag < 0) {
    char where[64];
    std::snprintf(where, sizeof(where), "forward solve failed at tau = %.6g", t);
    return failure(where, flag);
  }
  GAITOPT_CV(CVodeGetQuad(mem, &t, q));
  stats.forward_seconds = secondsSince(start);
  CVodeGetNumSteps(mem, &stats.forward_steps);
  CVodeGetNumRhsEvals(mem, &stats.forward_rhs_evals);

  z1 = view(y);
  takeoffResidual(p, ws, z1, c, gradient ? &dc : nullptr);
  value.running_cost = N_VGetArrayPointer(q)[0];
  value.net_work = N_VGetArrayPointer(q)[1];
  value.physical_penalty = physical.active() ? N_VGetArrayPointer(q)[2] : 0.0;
  value.residual_norm = c.norm();
  value.penalty = opt.penalty_weight * c.squaredNorm();  // g of eq. 20
  value.regularisation = 0.0;
  for (int j = 0; j < nv; ++j)
    value.regularisation += V.col(j).dot(mass * V.col(j));  // exact for piecewise linear v
  value.regularisation *= opt.torque_weight;
  value.objective =
      value.penalty + value.running_cost + value.regularisation + value.physical_penalty;
  if (!std::isfinite(value.objective)) return failure("non-finite objective", 0);
  return {};
}

AdjointStatus AdjointGradient::Impl::backward(int first, int count, double tolerance) {
  const auto start = std::chrono::steady_clock::now();
  first_column = first;
  column_count = count;
  // Lambda(1): dphi/dz1 for the gradient (the penalty of eq. 20), dc_i/dz1 for row i of c.
  Eigen::Map<Eigen::MatrixXd> lambda1(N_VGetArrayPointer(yB), nz, ncol);
  lambda1.setZero();
  if (first == 0) lambda1.col(0).noalias() = dc.transpose() * (2.0 * opt.penalty_weight * c);
  for (int j = std::max(first, 1); j < first + count; ++j)
    lambda1.col(j) = dc.row(j - 1).transpose();
  view(qB).setZero();
  if (!backward_ready) {
    // Adams with fixed-point iteration: the costate equation is linear and no stiffer than the
    // state's, and it needs no Newton matrix of the (nz x 15)-long stacked costate.
    GAITOPT_CV(CVodeCreateB(mem, CV_ADAMS, &which));
    GAITOPT_CV(CVodeInitB(mem, which, &Impl::rhsB, 1.0, yB));
    GAITOPT_CV(CVodeSetUserDataB(mem, which, this));
    GAITOPT_CV(CVodeSetErrHandlerFn(CVodeGetAdjCVodeBmem(mem, which), &Impl::errorHandler, this));
    GAITOPT_CV(CVodeSetMaxNumStepsB(mem, which, opt.max_steps));
    GAITOPT_CV(CVodeSetNonlinearSolverB(mem, which, nlsB));
    GAITOPT_CV(CVodeQuadInitB(mem, which, &Impl::quadratureB, qB));
    GAITOPT_CV(CVodeSetQuadErrConB(mem, which, SUNTRUE));
    backward_ready = true;
  } else {
    GAITOPT_CV(CVodeReInitB(mem, which, 1.0, yB));
    GAITOPT_CV(CVodeQuadReInitB(mem, which, qB));
  }
  // The inactive columns stay exactly zero but count in CVODES's RMS norms: scaling the
  // tolerances by sqrt(count / columns) makes the error test on the active ones exactly that
  // of a solve of those alone at `tolerance` (atol in the options' ratio to rtol).
  const double rtol = tolerance * std::sqrt(static_cast<double>(count) / ncol);
  if (rtol != backward_tolerance) {
    const double atol = rtol * opt.atol_adjoint / opt.rtol_adjoint;
    GAITOPT_CV(CVodeSStolerancesB(mem, which, rtol, atol));
    GAITOPT_CV(CVodeQuadSStolerancesB(mem, which, rtol, atol));
    backward_tolerance = rtol;
  }
  cache_valid = false;
  // Through the nodes from the last to the first, the moments read at each by CVODES's
  // interpolation (CV_NORMAL: the step sequence is that of one call to tau = 0).
  node_moments.col(M - 1).setZero();
  sunrealtype t = 0.0;
  for (int k = M - 2; k >= 0; --k) {
    const int flag = CVodeB(mem, static_cast<double>(k) / (M - 1), CV_NORMAL);
    if (flag < 0) return failure("backward (costate) solve failed", flag);
    GAITOPT_CV(CVodeGetQuadB(mem, which, &t, qB));
    node_moments.col(k) = view(qB);
  }
  GAITOPT_CV(CVodeGetB(mem, which, &t, yB));
  void* memB = CVodeGetAdjCVodeBmem(mem, which);
  CVodeGetNumSteps(memB, &stats.backward_steps);
  CVodeGetNumRhsEvals(memB, &stats.backward_rhs_evals);
  stats.backward_seconds = secondsSince(start);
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

AdjointStatus AdjointGradient::Impl::gradientFromColumn0(
    const Eigen::Ref<const Eigen::MatrixXd>& controlsV, Eigen::VectorXd& grad_z0p,
    Eigen::MatrixXd& grad_V) {
  const Eigen::Map<const Eigen::MatrixXd> lambda0(N_VGetArrayPointer(yB), nz, ncol);
  grad_z0p.resize(p.nz0());
  grad_V.resize(M, nv);
  grad_z0p.noalias() = D.transpose() * lambda0.col(0);  // eq. 33
  hatIntegrals(0, grad_V);                              // eq. 34
  if (opt.torque_weight != 0.0) grad_V.noalias() += 2.0 * opt.torque_weight * mass * controlsV;
  if (!grad_z0p.allFinite() || !grad_V.allFinite()) return failure("non-finite gradient", 0);
  return {};
}

AdjointStatus AdjointGradient::Impl::jacobianFromColumns(Eigen::MatrixXd& dc_dz0p,
                                                         Eigen::MatrixXd& dc_dV) {
  const Eigen::Map<const Eigen::MatrixXd> lambda0(N_VGetArrayPointer(yB), nz, ncol);
  dc_dz0p.noalias() = lambda0.rightCols(nc).transpose() * D;  // eq. 33 per row of c
  dc_dV.resize(nc, M * nv);
  for (int i = 0; i < nc; ++i) {  // eq. 34 per row of c
    hatIntegrals(1 + i, scratch_V);
    dc_dV.row(i) = scratch_V.reshaped().transpose();
  }
  if (!dc_dz0p.allFinite() || !dc_dV.allFinite()) return failure("non-finite Jacobian", 0);
  return {};
}

#undef GAITOPT_CV

AdjointGradient::AdjointGradient(const GaitProblem& problem, int nodes,
                                 const AdjointOptions& options) {
  if (nodes < 2) throw std::invalid_argument("AdjointGradient: at least 2 control nodes");
  if (!(options.rtol > 0.0) || !(options.atol > 0.0) || !(options.rtol_adjoint > 0.0) ||
      !(options.atol_adjoint > 0.0))
    throw std::invalid_argument("AdjointGradient: tolerances must be positive");
  if (!(options.jacobian_tolerance > 0.0))
    throw std::invalid_argument("AdjointGradient: tolerances must be positive");
  if (options.max_steps <= 0 || options.checkpoint_steps <= 0)
    throw std::invalid_argument("AdjointGradient: step limits must be positive");
  if (!(options.penalty_weight >= 0.0) || !(options.torque_weight >= 0.0) ||
      !(options.physical.weight >= 0.0))
    throw std::invalid_argument("AdjointGradient: weights must be non-negative");
  if (!(options.physical.friction_coefficient >= 0.0))
    throw std::invalid_argument("AdjointGradient: the friction coefficient must be non-negative");
  impl_ = std::make_unique<Impl>(problem, nodes, options);
}

AdjointGradient::~AdjointGradient() = default;

int AdjointGradient::nodes() const { return impl_->M; }
const GaitProblem& AdjointGradient::problem() const { return impl_->p; }
const AdjointOptions& AdjointGradient::options() const { return impl_->opt; }
const AdjointStats& AdjointGradient::stats() const { return impl_->stats; }

const Eigen::VectorXd& AdjointGradient::lastTakeoffResidual() const { return impl_->c; }
const Eigen::VectorXd& AdjointGradient::finalState() const { return impl_->z1; }

AdjointStatus AdjointGradient::evaluate(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                                        const Eigen::Ref<const Eigen::MatrixXd>& V,
                                        ObjectiveValue& value) {
  return impl_->forward(z0p, V, value, false);
}

AdjointStatus AdjointGradient::evaluate(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                                        const Eigen::Ref<const Eigen::MatrixXd>& V,
                                        ObjectiveValue& value, Eigen::VectorXd& grad_z0p,
                                        Eigen::MatrixXd& grad_V) {
  Impl& m = *impl_;
  AdjointStatus status = m.forward(z0p, V, value, true);
  if (!status.ok) return status;
  status = m.backward(0, 1, m.opt.rtol_adjoint);
  if (!status.ok) return status;
  return m.gradientFromColumn0(V, grad_z0p, grad_V);
}

AdjointStatus AdjointGradient::evaluate(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                                        const Eigen::Ref<const Eigen::MatrixXd>& V,
                                        ObjectiveValue& value, Eigen::VectorXd& grad_z0p,
                                        Eigen::MatrixXd& grad_V, Eigen::MatrixXd& dc_dz0p,
                                        Eigen::MatrixXd& dc_dV) {
  Impl& m = *impl_;
  AdjointStatus status = m.forward(z0p, V, value, true);
  if (!status.ok) return status;
  status = m.backward(0, m.ncol, m.opt.rtol_adjoint);
  if (!status.ok) return status;
  status = m.gradientFromColumn0(V, grad_z0p, grad_V);
  if (!status.ok) return status;
  return m.jacobianFromColumns(dc_dz0p, dc_dV);
}

AdjointStatus AdjointGradient::takeoffJacobian(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                                               const Eigen::Ref<const Eigen::MatrixXd>& V,
                                               ObjectiveValue& value, Eigen::MatrixXd& dc_dz0p,
                                               Eigen::MatrixXd& dc_dV) {
  Impl& m = *impl_;
  AdjointStatus status = m.forward(z0p, V, value, true);
  if (!status.ok) return status;
  status = m.backward(1, m.nc, m.opt.jacobian_tolerance);
  if (!status.ok) return status;
  return m.jacobianFromColumns(dc_dz0p, dc_dV);
}

}  // namespace gaitopt
