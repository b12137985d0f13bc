// The objective of the reference's Bolza problem and its exact gradient by the adjoint method
// (section 3, eq. 30-34): one forward solve of z on tau in [0, 1] with SUNDIALS CVODES keeping
// checkpoints, then one backward solve of the costate with CVODES's adjoint module, whose
// quadratures give the gradient with respect to the controls. The support and the flight phase
// do not interact inside the interval, and each is integrated alone (possibly at once,
// AdjointOptions::phase_executor), restarting at every control node, where the controls kink.
// The support phase is integrated in two parts that meet at a node about two thirds in: from
// landing forward and from take-off backward (AdjointOptions::two_sided_support), so that the
// flight phase with the second part runs beside the first.
//
// Controls: per phase, piecewise linear on a uniform grid of M nodes tau_k = k / (M - 1); the
// (M x 2N) matrix V holds node k in row k, columns v = (u_s, u_f), the joint accelerations
// [rad/s^2] whose torques n = (n_s, n_f) [N m] the hybrid dynamics give
// (core/problem/bolza_dynamics.hpp).
//
// Objective:
//   J(z0', V) = W ||c||^2 + int_0^1 (L(z, v) + P(z, v)) dtau
//               + rho int_0^1 ||n||^2 dtau,
// z solving dz/dtau = f(z, v) (eq. 19) from z(0) = z0(z0') (eq. 22-25), c the continuity
// residual (2 nq; eq. 20's take-off residual, or with two-sided support its base rows at
// take-off and in its support rows the two support parts' mismatch where they meet: zero
// exactly where eq. 20's is), L the running cost (core/problem/running_cost.hpp; the net work f0 of
// eq. 18 by default, whose integral is the step's net actuator work [J], eq. 9), P the
// physical-validity penalty (core/problem/physical_penalty.hpp; zero unless
// AdjointOptions::physical switches a condition on), which enters the costate as L does.
//
// Sign convention: CVODES's costate is the reference's -lambda. With lambda at each part's end
// from dphi/dc and
// lambda' = -(df/dz)^T lambda - (dg/dz)^T backward, dJ/dz0' = (dz0/dz0')^T lambda(0) (eq. 33)
// and dJ/dV(k, j) = int_0^1 (dg/dv + lambda^T df/dv)_j h_k dtau (eq. 34), h_k the hat function
// of node k. The gradient in V is the Euclidean one of the node values (not the L2 one of the
// function space: multiply by the inverse of the hat functions' mass matrix for that).
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <memory>
#include <string>

#include "core/problem/gait_problem.hpp"
#include "core/problem/physical_constraints.hpp"
#include "core/problem/running_cost.hpp"
#include "core/solver/phase_executor.hpp"

namespace gaitopt {

struct AdjointOptions {
  CostOptions cost;             // the running cost (net work by default)
  double penalty_weight = 1e3;  // W of eq. 20 [J per unit of squared residual]
  double torque_weight = 0.0;   // rho [J / (N m)^2 per unit tau]: torque-squared regularisation
  // Physical-validity conditions held by a penalty in the running cost (none by default;
  // core/problem/physical_penalty.hpp).
  PhysicalConstraints physical;
  // Integration tolerances of the state and the cost integrals (forward), and of the costate
  // and the gradient quadratures (backward); the integrals are in the error test.
  double rtol = 1e-10;
  double atol = 1e-10;
  double rtol_adjoint = 1e-10;
  double atol_adjoint = 1e-10;
  // rtol = atol of the cost integrals in the forward error test, where larger than the state's
  // (0: the state's). They are read once, at tau = 1, where the state's error comes amplified
  // into c; what the minimiser needs of them is far fewer digits.
  double integral_tolerance = 0.0;
  // rtol of the costate solves of takeoffJacobian (atol in the ratio above): its rows serve
  // the projection and the restoration, which need less than the gradient.
  double jacobian_tolerance = 1e-10;
  long max_steps = 200000;  // forward and backward step limits of each node interval
  // Forward steps each node interval's CVODES memory stores for its backward solve, at first.
  // The whole forward solution is kept: recomputed between checkpoints in every backward solve,
  // a gradient cost 73 ms instead of 52 ms (five-link, M = 10; docs/performance.md), and the
  // costate's steps would stop at the checkpoints. A solve that takes more steps grows its
  // interval's store (twice, or to that solve's steps) and is solved again, so the numbers do
  // not depend on this. The solver's intervals take up to about 120 steps; each stored step
  // is two CVODES vectors, allocated with the store.
  int checkpoint_steps = 128;
  // The steps a phase's stores may hold together: the memory a stiff solve may take. A solve
  // whose store cannot grow enough keeps its checkpoints, and the backward solve recomputes.
  long max_stored_steps = 20000;
  // Raised by another thread: the integration in progress stops at its next right-hand side
  // evaluation (within milliseconds) and the evaluation reports `cancelled`.
  const std::atomic<bool>* cancel = nullptr;
  // The support phase in two parts that meet at a control node about two thirds in, the second
  // integrated backward from take-off (so that the flight phase and it run beside the first;
  // c is then their mismatch there, core/solver/adjoint_gradient_impl.hpp), or (false) in one
  // from landing to take-off, where c is eq. 20's. Both vanish on the same periodic steps.
  bool two_sided_support = true;
  // Runs the support and the flight phase's solves of each evaluation, possibly at once on two
  // threads (core/solver/phase_executor.hpp); null: one after the other on the caller's thread.
  // The results do not depend on it.
  PhaseExecutor* phase_executor = nullptr;
};

// The objective and its pieces.
struct ObjectiveValue {
  double objective = 0.0;       // J [J]
  double running_cost = 0.0;    // int of the running cost dtau [J, or N^2 m^2 s for torque squared]
  double net_work = 0.0;        // int f0 dtau: the step's net actuator work [J], whatever the cost
  double penalty = 0.0;         // W ||c||^2 [J] (eq. 20)
  double regularisation = 0.0;  // rho int ||v||^2 dtau [J]
  double physical_penalty = 0.0;  // int P dtau, the physical-validity penalty [J]
  double residual_norm = 0.0;     // ||c|| (mixed units: rad, m, rad/s, m/s)
};

struct AdjointStatus {
  bool ok = true;
  bool cancelled = false;  // stopped by AdjointOptions::cancel
  std::string message;     // empty when ok
};

// Statistics of the last solve: steps and right-hand sides of both phases' integrations
// together, wall times of the whole.
struct AdjointStats {
  long forward_steps = 0;
  long backward_steps = 0;
  long forward_rhs_evals = 0;
  long backward_rhs_evals = 0;
  double forward_seconds = 0.0;   // landing state, state and cost integration
  double backward_seconds = 0.0;  // costate and gradient quadratures
};

// One gradient evaluator per thread: the CVODES memories and all buffers are allocated once and
// reused by every evaluation. Not copyable.
class AdjointGradient {
 public:
  // `nodes` = M >= 2 control nodes per phase. Throws std::invalid_argument for M < 2 or bad
  // options, std::runtime_error when SUNDIALS cannot allocate.
  AdjointGradient(const GaitProblem& problem, int nodes, const AdjointOptions& options = {});
  ~AdjointGradient();
  AdjointGradient(const AdjointGradient&) = delete;
  AdjointGradient& operator=(const AdjointGradient&) = delete;

  int nodes() const;
  const GaitProblem& problem() const;
  const AdjointOptions& options() const;
  const AdjointStats& stats() const;

  // J at (z0' (nz0), V (M x 2N)) by a forward solve only.
  AdjointStatus evaluate(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                         const Eigen::Ref<const Eigen::MatrixXd>& V, ObjectiveValue& value);

  // J at (z0', V) by a forward solve at rtol = atol = `tolerance` (> 0) instead of the
  // options': a cheaper c where less accuracy serves (a restoration's first corrections).
  AdjointStatus evaluateAtTolerance(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                                    const Eigen::Ref<const Eigen::MatrixXd>& V, double tolerance,
                                    ObjectiveValue& value);

  // J and its gradient: grad_z0p (nz0) and grad_V (M x 2N), resized if needed.
  AdjointStatus evaluate(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                         const Eigen::Ref<const Eigen::MatrixXd>& V, ObjectiveValue& value,
                         Eigen::VectorXd& grad_z0p, Eigen::MatrixXd& grad_V);

  // The continuity residual c (2 nq) at (z0', V) and its Jacobian: dc_dz0p (2 nq x nz0) and
  // dc_dV (2 nq x M 2N, V's entries column-major), one costate per row of c (eq. 30-34 with
  // the running cost left out, from dc_i at each part's end), all of them in one backward solve as
  // the columns of one matrix costate. `value` as from evaluate(). The costate solves at rtol
  // `costate_tolerance` when it is positive, else at the options' jacobian_tolerance; the
  // forward solve, and so c, at the options' own accuracy either way.
  AdjointStatus takeoffJacobian(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                                const Eigen::Ref<const Eigen::MatrixXd>& V, ObjectiveValue& value,
                                Eigen::MatrixXd& dc_dz0p, Eigen::MatrixXd& dc_dV,
                                double costate_tolerance = 0.0);

  // The gradient and the take-off Jacobian at one point, from one forward and one backward
  // solve: every costate column at the gradient's tolerance (rtol_adjoint).
  AdjointStatus evaluate(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                         const Eigen::Ref<const Eigen::MatrixXd>& V, ObjectiveValue& value,
                         Eigen::VectorXd& grad_z0p, Eigen::MatrixXd& grad_V,
                         Eigen::MatrixXd& dc_dz0p, Eigen::MatrixXd& dc_dV);

  // The continuity residual c of the last forward solve (2 nq).
  const Eigen::VectorXd& lastTakeoffResidual() const;

  // The take-off state of the last successful forward solve (nz): the flight phase's end, and in
  // the support rows its support coordinates (two-sided) or the support phase's end.
  const Eigen::VectorXd& finalState() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace gaitopt
