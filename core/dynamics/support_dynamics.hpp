// Support phase (eq. 2-6): the stance foot is held fixed at the world origin and the base
// position p is eliminated, so the state is w_s = (x_s, xd_s) with x_s = (theta, phi), the first
// Model::n_support coordinates. The ground reaction force on the stance foot comes with it.
#pragma once

#include <Eigen/Core>

#include "core/dynamics/workspace.hpp"
#include "core/model/model.hpp"

namespace gaitopt {

// The full state the support coordinates imply: base position p = -h(theta, phi) and
// velocity pd = -(J theta_d + R phi_d) (eq. 2-3), in scalar S, in place on q, qd (nq each)
// whose first n_support entries are given. Leaves the placements (world ones included) and
// velocities at the completed (q, qd) in `tree` (found at p = 0, then translated).
template <typename S>
void completeSupportState(const Model& model, TreeData<S>& tree, int stance, VectorX<S>& q,
                          VectorX<S>& qd);

extern template void completeSupportState<double>(const Model&, TreeData<double>&, int,
                                                  VectorX<double>&, VectorX<double>&);
extern template void completeSupportState<Dual>(const Model&, TreeData<Dual>&, int, VectorX<Dual>&,
                                                VectorX<Dual>&);

// Support-phase dynamics and their exact derivatives; sized once from the model.
struct SupportDynamics {
  explicit SupportDynamics(const Model& model);
  Eigen::VectorXd x, xd;     // full coordinates and velocities (nq) the support state implies
  Eigen::VectorXd xdd;       // full accelerations (nq); the support ones are xdd.head(n_support)
  Eigen::VectorXd grf;       // force of the ground on the stance foot (contact_dim), world axes [N]
  Eigen::MatrixXd dxdd_dxs;  // d xdd_s / d x_s  (n_support x n_support)
  Eigen::MatrixXd dxdd_dxsd;  // d xdd_s / d xd_s (n_support x n_support)
  Eigen::MatrixXd dxdd_dn;    // d xdd_s / d n    (n_support x N), = H_s^-1 P_s of eq. 40
  Eigen::MatrixXd dgrf_dxs;   // (contact_dim x n_support)
  Eigen::MatrixXd dgrf_dxsd;  // (contact_dim x n_support)
  Eigen::MatrixXd dgrf_dn;    // (contact_dim x N)
};

// Accelerations and ground force at support state (x_s, xd_s) (n_support each) with joint
// torques n (N), contact `stance` fixed (returns false, like flightForwardDynamics, on a
// singular inertia or contact Jacobian): H xdd + C xd + g = S^T n + Jc^T grf and Jc xdd + Jc_dot xd
// = 0.
[[nodiscard]] bool supportForwardDynamics(const Model& model, Workspace& ws, int stance,
                                          const Eigen::Ref<const Eigen::VectorXd>& x_s,
                                          const Eigen::Ref<const Eigen::VectorXd>& xd_s,
                                          const Eigen::Ref<const Eigen::VectorXd>& n,
                                          SupportDynamics& out);

// The same, plus the derivatives of xdd_s and grf w.r.t. x_s, xd_s and n (eq. 38), by the
// implicit function theorem on the constrained inverse dynamics (differentiated exactly).
[[nodiscard]] bool supportForwardDynamicsDerivatives(const Model& model, Workspace& ws, int stance,
                                                     const Eigen::Ref<const Eigen::VectorXd>& x_s,
                                                     const Eigen::Ref<const Eigen::VectorXd>& xd_s,
                                                     const Eigen::Ref<const Eigen::VectorXd>& n,
                                                     SupportDynamics& out);

// The derivatives of the constrained dynamics' residuals H xdd + b - Jc^T grf (into
// ws.dres_dstate, nq x 2 n_support) and of the stance point's acceleration (ws.dcon_dstate,
// contact_dim x 2 n_support) w.r.t. (x_s, xd_s), through the state completion, at fixed
// accelerations xdd (nq) and ground force grf: the implicit function theorem's right-hand
// sides for the forward and the hybrid dynamics alike. Takes the completed velocities xd (nq)
// with ws.tree at the completed state, as completeSupportState leaves them (both dynamics have
// them already). Analytic (rnea_derivatives.hpp).
void supportResidualDerivatives(const Model& model, Workspace& ws, int stance,
                                const Eigen::Ref<const Eigen::VectorXd>& xd,
                                const Eigen::Ref<const Eigen::VectorXd>& xdd,
                                const Eigen::Ref<const Eigen::VectorXd>& grf);

// The same by forward-mode differentiation of the completion, the RNEA pass and the contact
// acceleration: the oracle the analytic derivatives are tested against. Leaves dual
// placements in ws.tree_ad.
void supportResidualDerivativesAD(const Model& model, Workspace& ws, int stance,
                                  const Eigen::Ref<const Eigen::VectorXd>& x_s,
                                  const Eigen::Ref<const Eigen::VectorXd>& xd_s,
                                  const Eigen::Ref<const Eigen::VectorXd>& xdd,
                                  const Eigen::Ref<const Eigen::VectorXd>& grf);

}  // namespace gaitopt
