// AdjointGradient's state (core/solver/adjoint_gradient.hpp), shared by the files that make it
// up: adjoint_gradient.cpp (set-up and the public calls), adjoint_callbacks.cpp (CVODES's
// right-hand sides and the linearisation they share), adjoint_forward.cpp (the state with
// checkpoints) and adjoint_backward.cpp (the costates and the gradient quadratures).
// Internal to core/solver.
#pragma once

#include <string>

#include "core/problem/physical_penalty.hpp"
#include "core/problem/problem_workspace.hpp"
#include "core/solver/adjoint_gradient.hpp"
#include "core/solver/sundials_handles.hpp"

namespace gaitopt {

struct AdjointGradient::Impl {
  Impl(const GaitProblem& problem, int nodes, const AdjointOptions& options);

  // ---- adjoint_forward.cpp ----
  // At the tolerances rtol, atol (the options' but for evaluateAtTolerance).
  AdjointStatus forward(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                        const Eigen::Ref<const Eigen::MatrixXd>& controlsV, ObjectiveValue& value,
                        bool gradient, double rtol, double atol);

  // ---- adjoint_backward.cpp ----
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
  AdjointStatus gradientFromColumn0(Eigen::VectorXd& grad_z0p, Eigen::MatrixXd& grad_V);
  AdjointStatus jacobianFromColumns(Eigen::MatrixXd& dc_dz0p, Eigen::MatrixXd& dc_dV);

  // ---- adjoint_callbacks.cpp ----
  // v(tau) into `v`.
  void controls(double t);
  // A = df/dz, B = df/dv and, when the gradient's column is integrated, df0/dz, df0/dv at
  // (tau, z), reused while (tau, z) is unchanged (CVODES calls the costate and the quadrature
  // at the same point). df0 is the running cost's plus the physical penalty's.
  bool linearise(double t, const Eigen::Map<Eigen::VectorXd>& z);
  bool cancelRequested();
  void noteDynamicsFailure(double t);
  // CVODES's callbacks (no allocation: everything lives here).
  static int rhs(sunrealtype t, N_Vector yv, N_Vector ydot, void* data);
  static int errorWeights(N_Vector yv, N_Vector ewt, void* data);
  static int rhsB(sunrealtype t, N_Vector yv, N_Vector lv, N_Vector ldot, void* data);
  static int quadratureB(sunrealtype t, N_Vector yv, N_Vector lv, N_Vector qdot, void* data);
  static void errorHandler(int code, const char* module, const char* function, char* msg,
                           void* data);

  // ---- adjoint_gradient.cpp ----
  // A failed status saying what failed, with CVODES's flag and messages.
  AdjointStatus failure(const std::string& what, int flag) const;

  GaitProblem p;
  ProblemWorkspace ws;
  AdjointOptions opt;
  PhysicalPenalty physical;  // the penalty of AdjointOptions::physical
  int M, nz, nv, nc;
  // The cost integrals integrated after the state in y (running cost, net work,
  // regularisation[, physical penalty]): the fourth only when a condition is on.
  int n_integrals;
  // The backward problem's ncol = 1 + nc columns: the gradient's costate and one per row of c,
  // so that one backward solve gives the gradient, the take-off Jacobian or both, each
  // linearisation A, B of the dynamics shared by all of them; [first_column, + column_count)
  // are integrated, the others stay zero.
  int ncol;
  AdjointStats stats;
  double forward_rtol = 0.0, forward_atol = 0.0;  // of the forward solve in progress
  int first_column = 0, column_count = 1;
  double backward_tolerance = 0.0;  // rtol the backward problem is set to

  Eigen::MatrixXd V;  // the controls of the current solve (M x nv)
  Eigen::VectorXd v, gv;
  Eigen::VectorXd f_scratch;  // the f that bolzaDynamics writes when its Jacobians are wanted
  Eigen::MatrixXd A, B;
  Eigen::VectorXd df0dz, df0dv;
  Eigen::VectorXd dPdz, dPdv;  // the regularisation's and physical penalty's shares of them
  bool cache_valid = false;
  double cache_t = 0.0;
  Eigen::VectorXd cache_z;
  Eigen::VectorXd z0, z1;
  Eigen::MatrixXd D;  // dz0/dz0'
  Eigen::VectorXd c;
  Eigen::MatrixXd dc;
  Eigen::MatrixXd node_moments;  // qB at node k in column k (2 nv ncol x M)
  Eigen::MatrixXd scratch_V;     // M x nv

  bool cancelled = false;
  bool dynamics_failed = false;
  std::string dynamics_message, cvodes_message;

  // Creation order (sundials_handles.hpp): destroyed in reverse.
  sundials::Context ctx;
  sundials::Vector y, yB, qB;           // y = (z, the cost integrals)
  sundials::NonlinearSolver nls, nlsB;  // the state's and the costate's fixed-point iterations
  sundials::Cvode mem;
  int which = -1;
  bool forward_ready = false, backward_ready = false;
};

// Returns the failure from the enclosing Impl member when a CVODES call fails.
#define GAITOPT_CV(call)                                   \
  do {                                                     \
    const int flag_ = (call);                              \
    if (flag_ < 0) return failure(#call " failed", flag_); \
  } while (0)

}  // namespace gaitopt
