// Hybrid dynamics (Featherstone, RBDA section 9.2) of both phases: the joint accelerations
// theta_dd = u are given, the joint torques n and the unactuated accelerations follow (the
// base's, and in support the ground force). It is the same equation of motion as the forward
// dynamics (support_dynamics.hpp, flight_dynamics.hpp), solved for the other unknowns: with n
// from here the forward dynamics give back theta_dd = u. The gait problem takes u as its
// controls, so that the joints are double integrators of them and only the unactuated base
// (the body pivoting about its foot, or drifting in flight) is left to the dynamics: torques
// as controls make light links (a foot on its contact point, a leg turning about its own axis)
// respond to a newton metre by radians within a step.
//
// With coordinates x = (theta, b), b the base's (phi, p), and H, the bias C xd + g, Jc split
// into their joint (a) and base (b) blocks:
//   flight:  H_bb b_dd = -(bias_b + H_ba u),            n = H_aa u + H_ab b_dd + bias_a
//   support: [H_bb  -Jc_b^T] [b_dd]   [-(bias_b + H_ba u)     ]
//            [Jc_b     0   ] [grf ] = [-(Jc_dot xd + Jc_a u)  ],  n = H_aa u + H_ab b_dd + bias_a -
//            Jc_a^T grf
// (support: the full state completed from (x_s, xd_s) as in completeSupportState). The base
// block is small (3 or 6 rows, plus the contact's 2 or 3): its factorisation replaces H's.
// Derivatives by the implicit function theorem on the same residuals at fixed (xdd, grf, n).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "core/dynamics/workspace.hpp"
#include "core/model/model.hpp"

namespace gaitopt {

// Flight with theta_dd prescribed; sized once from the model.
struct FlightHybrid {
  explicit FlightHybrid(const Model& model);
  Eigen::VectorXd xdd;       // (nq): u, then the base's accelerations [rad/s^2, m/s^2]
  Eigen::VectorXd n;         // (N) joint torques [N m, N]
  Eigen::MatrixXd dxdd_dx;   // (nq x nq), its joint rows zero
  Eigen::MatrixXd dxdd_dxd;  // (nq x nq), its joint rows zero
  Eigen::MatrixXd dxdd_du;   // (nq x N), its joint rows the identity
  Eigen::MatrixXd dn_dx;     // (N x nq)
  Eigen::MatrixXd dn_dxd;    // (N x nq)
  Eigen::MatrixXd dn_du;     // (N x N)
  // Scratch: the base block's factorisation and right-hand sides (nb base coordinates).
  Eigen::LLT<Eigen::MatrixXd> base_llt;
  Eigen::MatrixXd rhs;    // (nb x 2 nq)
  Eigen::MatrixXd rhs_u;  // (nb x N)
};

// n and xdd at the flight state (x, xd) (nq each) with joint accelerations u (N). Returns false
// when H is singular (an Euler-angle singularity) or a result is not finite.
[[nodiscard]] bool flightHybridDynamics(const Model& model, Workspace& ws,
                                        const Eigen::Ref<const Eigen::VectorXd>& x,
                                        const Eigen::Ref<const Eigen::VectorXd>& xd,
                                        const Eigen::Ref<const Eigen::VectorXd>& u,
                                        FlightHybrid& out);

// The same, with the derivatives of xdd and n w.r.t. x, xd and u.
[[nodiscard]] bool flightHybridDynamicsDerivatives(const Model& model, Workspace& ws,
                                                   const Eigen::Ref<const Eigen::VectorXd>& x,
                                                   const Eigen::Ref<const Eigen::VectorXd>& xd,
                                                   const Eigen::Ref<const Eigen::VectorXd>& u,
                                                   FlightHybrid& out);

// Support with the stance contact fixed at the world origin and theta_dd prescribed.
struct SupportHybrid {
  explicit SupportHybrid(const Model& model);
  Eigen::VectorXd x, xd;     // the full state (nq each) the support state implies
  Eigen::VectorXd xdd;       // (nq): u, then the base's; the support ones are xdd.head(n_support)
  Eigen::VectorXd n;         // (N) joint torques
  Eigen::VectorXd grf;       // force of the ground on the stance foot (contact_dim), world axes [N]
  Eigen::MatrixXd dxdd_dxs;  // d xdd_s / d x_s (n_support x n_support), joint rows zero
  Eigen::MatrixXd dxdd_dxsd;  // d xdd_s / d xd_s (n_support x n_support), joint rows zero
  Eigen::MatrixXd dxdd_du;    // d xdd_s / d u (n_support x N), joint rows the identity
  Eigen::MatrixXd dn_dxs, dn_dxsd, dn_du;        // (N x n_support), (N x n_support), (N x N)
  Eigen::MatrixXd dgrf_dxs, dgrf_dxsd, dgrf_du;  // (contact_dim x n_support, ..., x N)
  // Scratch: the base block and the contact's Schur complement Jc_b H_bb^-1 Jc_b^T,
  // factorised, and the right-hand sides of the base (rhs_b) and contact (rhs_c) rows.
  Eigen::LLT<Eigen::MatrixXd> base_llt;  // nb x nb
  Eigen::LLT<Eigen::MatrixXd> gram_llt;  // nc x nc
  Eigen::MatrixXd Hinv_JbT;              // nb x nc
  Eigen::MatrixXd gram;                  // nc x nc
  Eigen::MatrixXd rhs_b, rhs_c;          // nb x (2 n_support + N), nc x (2 n_support + N)
};

// n, xdd and grf at the support state (x_s, xd_s) (n_support each) with u (N), contact
// `stance` held. Returns false like supportForwardDynamics.
[[nodiscard]] bool supportHybridDynamics(const Model& model, Workspace& ws, int stance,
                                         const Eigen::Ref<const Eigen::VectorXd>& x_s,
                                         const Eigen::Ref<const Eigen::VectorXd>& xd_s,
                                         const Eigen::Ref<const Eigen::VectorXd>& u,
                                         SupportHybrid& out);

// The same, with the derivatives of xdd_s, n and grf w.r.t. x_s, xd_s and u.
[[nodiscard]] bool supportHybridDynamicsDerivatives(const Model& model, Workspace& ws, int stance,
                                                    const Eigen::Ref<const Eigen::VectorXd>& x_s,
                                                    const Eigen::Ref<const Eigen::VectorXd>& xd_s,
                                                    const Eigen::Ref<const Eigen::VectorXd>& u,
                                                    SupportHybrid& out);

}  // namespace gaitopt
