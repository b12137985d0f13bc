// The right-hand side f(z, v) of the Bolza problem on the reflected time tau (eq. 14-16, 19)
// and its Jacobians d f / d z (eq. 35) and d f / d v (eq. 40); and the net-work integrand
// f0(z, v) of eq. 18 with its gradients (eq. 41-42).
//
// The controls v = (u_s, u_f) (2N) are the joint accelerations of the two phases [rad/s^2 or
// m/s^2]; the joint torques n_s, n_f [N m or N] that produce them come from the hybrid
// dynamics (core/dynamics/hybrid_dynamics.hpp) at each instant, and every integrand of the
// problem (the energy of eq. 9 and 18, the costs, the physical conditions) is evaluated on
// those torques. This is eq. 5-8 written for the other unknowns, not a different model; with
// the torques as controls the light links of a 3D robot make the step's response to them
// too steep for the restoration and the minimisers (docs/solver.md).
#pragma once

#include <Eigen/Core>

#include "core/problem/gait_problem.hpp"
#include "core/problem/problem_workspace.hpp"

namespace gaitopt {

// The hybrid dynamics of the phases at state z (nz) and controls v (2N) into ws.support and
// ws.flight, with their derivatives when `derivatives`. Returns false when the dynamics fail
// (singular inertia, non-finite values). Every function below that reads ws expects it, for
// the phases it is given (a phase left out is neither computed nor read).
[[nodiscard]] bool phaseDynamics(const GaitProblem& problem, ProblemWorkspace& ws,
                                 const Eigen::Ref<const Eigen::VectorXd>& z,
                                 const Eigen::Ref<const Eigen::VectorXd>& v, bool derivatives,
                                 Phases phases = Phases::kBoth);

// dz/dtau = f(z, v) (nz): the support phase forward in time (alpha T), the flight phase
// backward ((alpha - 1) T). With df_dz (nz x nz) and df_dv (nz x 2N) non-null, also the
// Jacobians. Calls phaseDynamics itself. Returns false when the dynamics fail. The rows of a
// phase left out of `phases` are zero: a phase integrated alone keeps the other's state.
[[nodiscard]] bool bolzaDynamics(const GaitProblem& problem, ProblemWorkspace& ws,
                                 const Eigen::Ref<const Eigen::VectorXd>& z,
                                 const Eigen::Ref<const Eigen::VectorXd>& v,
                                 Eigen::Ref<Eigen::VectorXd> f, Eigen::MatrixXd* df_dz,
                                 Eigen::MatrixXd* df_dv, Phases phases = Phases::kBoth);

// f0 = T (alpha theta_d_s . n_s + (1 - alpha) theta_d_f . n_f) [W per unit tau], the actuators'
// net power (regeneration counted) on the reflected time, the torques from ws (phaseDynamics
// at (z, v), with derivatives when gradients are asked for); with non-null outputs also its
// gradients w.r.t. z (nz) and v (2N), through the torques' dependence on both. Over `phases`
// only: the share of each phase.
double netWorkIntegrand(const GaitProblem& problem, ProblemWorkspace& ws,
                        const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::VectorXd* df0_dz,
                        Eigen::VectorXd* df0_dv, Phases phases = Phases::kBoth);

// The chain rule through the torques: given g = d(integrand) / d(n_s, n_f) in
// ws.torque_slope, adds g^T dn/dz into dz (nz) and g^T dn/dv into dv (2N), for `phases`.
void chainThroughTorques(const GaitProblem& problem, ProblemWorkspace& ws, Eigen::VectorXd* dz,
                         Eigen::VectorXd* dv, Phases phases = Phases::kBoth);

}  // namespace gaitopt
