// The right-hand side f(z, v) of the Bolza problem on the reflected time tau (eq. 14-16, 19)
// and its Jacobians d f / d z (eq. 35) and d f / d v (eq. 40); and the net-work integrand
// f0(z, v) of eq. 18 with its gradients (eq. 41-42).
#pragma once

#include <Eigen/Core>

#include "core/problem/gait_problem.hpp"
#include "core/problem/problem_workspace.hpp"

namespace gaitopt {

// dz/dtau = f(z, v) (nz) for state z (nz) and controls v = (n_s, n_f) (2N) [N m]: the support
// phase forward in time (alpha T), the flight phase backward ((alpha - 1) T). With df_dz
// (nz x nz) and df_dv (nz x 2N) non-null, also the Jacobians. Returns false when the dynamics
// fail (singular inertia, non-finite values).
[[nodiscard]] bool bolzaDynamics(const GaitProblem& problem, ProblemWorkspace& ws,
                                 const Eigen::Ref<const Eigen::VectorXd>& z,
                                 const Eigen::Ref<const Eigen::VectorXd>& v,
                                 Eigen::Ref<Eigen::VectorXd> f, Eigen::MatrixXd* df_dz,
                                 Eigen::MatrixXd* df_dv);

// f0 = T (alpha theta_d_s . n_s + (1 - alpha) theta_d_f . n_f) [W per unit tau], the actuators'
// net power (regeneration counted) on the reflected time; with non-null outputs also its
// gradients w.r.t. z (nz) and v (2N).
double netWorkIntegrand(const GaitProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& z,
                        const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::VectorXd* df0_dz,
                        Eigen::VectorXd* df0_dv);

}  // namespace gaitopt
