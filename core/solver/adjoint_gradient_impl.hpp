// AdjointGradient's state (core/solver/adjoint_gradient.hpp), shared by the files that make it
// up: adjoint_gradient.cpp (set-up and the public calls), adjoint_callbacks.cpp (CVODES's
// right-hand sides and the linearisation they share), adjoint_forward.cpp (the state with
// checkpoints) and adjoint_backward.cpp (the costates and the gradient quadratures).
// Internal to core/solver.
//
// The support and flight states do not interact inside tau in (0, 1): each phase is integrated
// alone (PhaseIntegration), forward and backward, on its own CVODES memory and workspace. Each
// then takes the steps its own dynamics need (on biped12 the flight phase takes a quarter of the
// support phase's), where one integration of both evaluated both at every step of either, and
// the two can run at once on two threads (AdjointOptions::phase_executor). They meet at the
// ends: the landing state z0 starts both, c reads both, and the costates at tau = 0 and the
// quadratures are the sums of the parts' (the costate equation is linear and block-diagonal but
// for alpha's row, which collects every part's share).
//
// The support phase, the longer, is integrated in two parts that meet at a control node tau_m
// about two thirds in: from the landing state forward to tau_m, and from the take-off state (the
// flight phase's end, whose support coordinates it takes) backward in tau to tau_m, reflected
// as the flight phase is (sigma = 1 - tau). The continuity residual c is then the two parts'
// mismatch at tau_m in the support coordinates, with the base rows of eq. 20's at take-off:
// zero exactly when the take-off residual is, and each part's costate has its terminal value at
// once. So the first part runs on one thread while the flight phase and the second part run on
// the other, forward and backward alike.
#pragma once

#include <string>
#include <vector>

#include "core/problem/physical_penalty.hpp"
#include "core/problem/problem_workspace.hpp"
#include "core/solver/adjoint_gradient.hpp"
#include "core/solver/phase_executor.hpp"
#include "core/solver/sundials_handles.hpp"

namespace gaitopt {

// One phase's share of the Bolza problem: its rows of z and alpha's, then its share of the cost
// integrals, as CVODES's state y; its rows of the costate and alpha's as the backward state, and
// the moments of its own controls' quadratures. The dynamics read the whole z (z_full: the
// other phase's rows stay at z0), so CVODES's vectors hold only what moves: its work per step
// (the Nordsieck history, the norms) grows with their length.
struct PhaseIntegration {
  // Integrates the node intervals from first_node to last_node (the phase's part of [0, 1];
  // first_node > last_node: backward in tau, on sigma = 1 - tau); its stores hold at most
  // max_stored steps together.
  PhaseIntegration(const GaitProblem& problem, Phases phase, int nodes, int first_node,
                   int last_node, const AdjointOptions& options, int n_integrals, int ncol,
                   long max_stored);

  // ---- adjoint_forward.cpp ----
  // From z_start (nz: the state at its first node) under the controls V (M x nv, read only) at
  // the tolerances rtol, atol; the state at its last node lands in z1, the cost integrals over
  // its part in `integrals`.
  AdjointStatus forward(const Eigen::VectorXd& z_start, const Eigen::MatrixXd& V, double rtol,
                        double atol);

  // ---- adjoint_backward.cpp ----
  // The costate columns [first, first + count) from their terminal values at the last node
  // (`terminal`, (rows + 1) x ncol: the phase's rows, then alpha's) to the first node, into yB,
  // and the moments of the quadratures at the nodes, into node_moments (column 0 with the
  // running cost as source).
  AdjointStatus backward(const Eigen::MatrixXd& terminal, int first, int count, double tolerance);

  // ---- adjoint_callbacks.cpp ----
  // A = df/dz, B = df/dv and, when the gradient's column is integrated, df0/dz, df0/dv at
  // (tau, z) for this phase, reused while (tau, z) is unchanged (CVODES calls the costate and
  // the quadrature at the same point). df0 is the running cost's plus the regularisation's
  // and the physical penalty's.
  bool linearise(double t, const Eigen::VectorXd& z);
  // z_full with this phase's rows and alpha's from CVODES's y.
  void expand(const double* y);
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
  // A failed status saying what failed (in which phase), with CVODES's flag and messages.
  AdjointStatus failure(const std::string& what, int flag) const;

  GaitProblem p;
  Phases phase;
  const char* name;  // "support phase: " or "flight phase: ", for messages
  ProblemWorkspace ws;
  const AdjointOptions& opt;
  PhysicalPenalty physical;
  int M, nz, nv, n_integrals, ncol;
  int row0, rows;             // this phase's rows of z: [row0, row0 + rows); y holds rows + 1
  int control0, na;           // this phase's controls in v: [control0, control0 + na)
  int alpha_row;              // z's last row
  int first_node, last_node;  // the part of [0, 1] integrated, from tau(first_node)
  bool reversed;              // backward in tau: CVODES's time is sigma = 1 - tau
  long max_stored_steps;      // what its stores may hold together
  AdjointStats stats;         // steps and right-hand sides of this phase's last solves
  AdjointStatus status;       // of the last call, for the caller once both phases are done
  double forward_rtol = 0.0, forward_atol = 0.0;    // the state's
  double integral_rtol = 0.0, integral_atol = 0.0;  // the cost integrals'
  int first_column = 0, column_count = 1;
  double tauOf(double t) const { return reversed ? 1.0 - t : t; }  // CVODES's time to tau

  const Eigen::MatrixXd* V = nullptr;  // the controls of the current solve
  Eigen::VectorXd z_full, f_full;      // the whole z and f (nz) the dynamics read and write
  Eigen::VectorXd v, gv;               // the controls (nv) and a quadrature's integrand (na)
  Eigen::MatrixXd A, B;
  Eigen::VectorXd df0dz, df0dv;
  Eigen::VectorXd dPdz, dPdv;  // the regularisation's and physical penalty's shares of them
  bool cache_valid = false;
  double cache_t = 0.0;
  Eigen::VectorXd cache_z;
  Eigen::VectorXd y_start;                     // y at the start of the interval being solved
  Eigen::VectorXd z1;                          // z at the last node (nz)
  double integrals[4] = {0.0, 0.0, 0.0, 0.0};  // running cost, net work, regularisation, P
  Eigen::MatrixXd node_moments;                // qB at node k in column k (2 na ncol x M)

  bool cancelled = false;
  bool dynamics_failed = false;
  std::string dynamics_message, cvodes_message;

  // One CVODES memory per node interval [tau_k, tau_k+1] (per run of them when M - 1 exceeds
  // kMaxIntervals), so that each integration starts afresh at a node: the controls' kinks there
  // put a jump into the state's second derivative, which a step across them meets as an error
  // of its order-2 term whatever its order. Integrated through, each kink cost the five-link
  // support phase about 30 steps, 13 of them failing the error test; restarted at order 1, its
  // solve took 258 steps instead of 350 (docs/solver.md). Each memory's forward solution is
  // kept for its own backward solve; the state, the costate and the quadratures' moments pass
  // from one to the next.
  struct Interval {
    int first_node = 0, last_node = 0;    // it spans [tau(first_node), tau(last_node)]
    sundials::NonlinearSolver nls, nlsB;  // the state's and the costate's fixed-point iterations
    sundials::Cvode mem;                  // after what it uses: destroyed first
    int which = -1;
    bool forward_ready = false, backward_ready = false;
    long stored_steps = 0;            // the forward steps its store holds for the backward solve
    double backward_tolerance = 0.0;  // rtol its backward problem is set to
  };
  static constexpr int kMaxIntervals = 32;  // bounds the memories a fine mesh of nodes makes
  long stored_steps = 0;                    // what the intervals' stores hold together
  // Node k's time on CVODES's axis (tau, or sigma when reversed).
  double nodeTime(int k) const { return tauOf(static_cast<double>(k) / (M - 1)); }
  // The costate at the first node (rows + 1) x ncol, in yB after a backward solve.
  Eigen::Map<const Eigen::MatrixXd> costate() const {
    return {N_VGetArrayPointer(yB.get()), rows + 1, ncol};
  }

  // Creation order (sundials_handles.hpp): destroyed in reverse.
  sundials::Context ctx;
  sundials::Vector y, yB, qB;  // y = (the phase's rows of z, alpha, the integrals)
  std::vector<Interval> intervals;
};

struct AdjointGradient::Impl final : PhaseTask {
  Impl(const GaitProblem& problem, int nodes, const AdjointOptions& options);

  // ---- adjoint_forward.cpp ----
  // The landing state and both phases at the tolerances rtol, atol (the options' but for
  // evaluateAtTolerance), then z1, the objective's pieces and c.
  AdjointStatus forward(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                        const Eigen::Ref<const Eigen::MatrixXd>& controlsV, ObjectiveValue& value,
                        bool gradient, double rtol, double atol);

  // c (and dc) from the parts' last forward solve, z1 with them.
  void continuityResidual(bool jacobian);

  // ---- adjoint_backward.cpp ----
  // The costates of the columns [first, first + count) after a forward solve with its
  // derivatives: column 0 is the gradient of J (from dphi/dc, the running cost and the
  // regularisation included), column 1 + i the continuity residual's row i (from dc_i/dc,
  // nothing else). Their value at tau = 0 lands in lambda0, the moments of the quadratures in
  // node_moments: every part's summed.
  AdjointStatus backward(int first, int count, double tolerance);
  // Column j's integrals of g_j h_k for every node k (eq. 34) into `node_integrals` (M x nv),
  // from the moments at the nodes.
  void hatIntegrals(int column, Eigen::Ref<Eigen::MatrixXd> node_integrals) const;
  // After backward(): dJ/dz0' (eq. 33) and dJ/dV (eq. 34) from column 0, and dc/dz0' and dc/dV
  // (V's entries column-major) from columns 1..nc.
  AdjointStatus gradientFromColumn0(Eigen::VectorXd& grad_z0p, Eigen::MatrixXd& grad_V);
  AdjointStatus jacobianFromColumns(Eigen::MatrixXd& dc_dz0p, Eigen::MatrixXd& dc_dV);

  // The pending solve, on the executor when there is one: run(0) the support phase's part on
  // [0, tau_m], run(1) the flight phase's and then (forward; before it backward) the support
  // phase's part on [tau_m, 1].
  void runPhases();
  void run(int phase) override;
  // The first failure of the integrations (a cancellation first), or ok.
  AdjointStatus phaseStatus() const;

  // ---- adjoint_gradient.cpp ----
  AdjointStatus failure(const std::string& what, int flag) const;

  GaitProblem p;
  ProblemWorkspace ws;  // the landing state and the take-off residual
  AdjointOptions opt;
  int M, nz, nv, nc;
  // The cost integrals integrated after the state in y (running cost, net work,
  // regularisation[, physical penalty]): the fourth only when a condition is on.
  int n_integrals;
  // The backward problem's ncol = 1 + nc columns: the gradient's costate and one per row of c,
  // so that one backward solve gives the gradient, the take-off Jacobian or both, each
  // linearisation A, B of the dynamics shared by all of them.
  int ncol;
  AdjointStats stats;
  // The support phase on [0, tau_m] and from take-off back to tau_m, the flight phase on
  // [0, 1].
  int meeting_node;
  PhaseIntegration support_early, support_late, flight;
  const PhaseIntegration* integrations[3];

  // The solve both phases run next (runPhases): forward at (rtol, atol), or backward.
  bool pending_forward = true;
  double pending_rtol = 0.0, pending_atol = 0.0;
  int pending_first = 0, pending_count = 1;
  double pending_tolerance = 0.0;

  Eigen::MatrixXd V;  // the controls of the current solve (M x nv)
  Eigen::VectorXd z0;
  // The take-off state: the flight phase's end, its support coordinates in the support rows too.
  Eigen::VectorXd z1;
  // The last successful forward solve's inputs, tolerances and value: its integration is what
  // the CVODES memories hold.
  bool last_forward_ok = false;
  double last_rtol = 0.0, last_atol = 0.0;
  Eigen::VectorXd last_z0p;
  ObjectiveValue last_value;
  Eigen::MatrixXd D;             // dz0/dz0'
  Eigen::VectorXd c;             // the continuity residual (2 nq)
  Eigen::MatrixXd dc;            // its base rows' Jacobian at take-off (takeoffResidual's at z1)
  Eigen::MatrixXd dphi_dc;       // dphi/dc per costate column (2 nq x ncol)
  Eigen::MatrixXd dphi_base;     // its base rows alone (the support rows zero)
  Eigen::MatrixXd lambda0;       // the costates at tau = 0 (nz x ncol)
  Eigen::MatrixXd node_moments;  // both phases' (2 nv ncol x M)
  Eigen::VectorXd late_start;    // z with the take-off state's support coordinates (nz)
  // The costates' terminal values ((rows + 1) x ncol) of each part.
  Eigen::MatrixXd terminal_early, terminal_late, terminal_flight;
  Eigen::MatrixXd scratch_V;  // M x nv
};

// Returns the failure from the enclosing member when a CVODES call fails.
#define GAITOPT_CV(call)                                   \
  do {                                                     \
    const int flag_ = (call);                              \
    if (flag_ < 0) return failure(#call " failed", flag_); \
  } while (0)

}  // namespace gaitopt
