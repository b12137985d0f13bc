// Flight phase (eq. 7-8): no external force; xdd = H^-1 (u - C xd - g) with u = (n, 0, 0).
#pragma once

#include <Eigen/Core>

#include "core/dynamics/workspace.hpp"
#include "core/model/model.hpp"

namespace gaitopt {

// Flight-phase accelerations and their exact derivatives; sized once from the model.
struct FlightDynamics {
  explicit FlightDynamics(const Model& model);
  Eigen::VectorXd xdd;       // (nq) [rad/s^2, m/s^2]
  Eigen::MatrixXd dxdd_dx;   // (nq x nq)
  Eigen::MatrixXd dxdd_dxd;  // (nq x nq)
  Eigen::MatrixXd dxdd_dn;   // (nq x N), = H^-1 P_f of eq. 40
};

// xdd at state (x, xd) (nq each) and joint torques n (N) [N m, N], into out.xdd. Returns false
// when H is not positive definite (an Euler-angle singularity) or the result is not finite.
[[nodiscard]] bool flightForwardDynamics(const Model& model, Workspace& ws,
                                         const Eigen::Ref<const Eigen::VectorXd>& x,
                                         const Eigen::Ref<const Eigen::VectorXd>& xd,
                                         const Eigen::Ref<const Eigen::VectorXd>& n,
                                         FlightDynamics& out);

// xdd and its derivatives w.r.t. x, xd and n (eq. 39), into out. The state derivatives come
// from d(inverse dynamics): d xdd = -H^-1 d(RNEA) at fixed xdd.
[[nodiscard]] bool flightForwardDynamicsDerivatives(const Model& model, Workspace& ws,
                                                    const Eigen::Ref<const Eigen::VectorXd>& x,
                                                    const Eigen::Ref<const Eigen::VectorXd>& xd,
                                                    const Eigen::Ref<const Eigen::VectorXd>& n,
                                                    FlightDynamics& out);

}  // namespace gaitopt
