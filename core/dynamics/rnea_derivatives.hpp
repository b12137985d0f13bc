// Exact partial derivatives of inverse dynamics (core/dynamics/rnea.hpp): analytic, from one
// recursive pass in world axes; and by forward-mode differentiation of the RNEA pass itself,
// the oracle the analytic derivatives are tested against.
#pragma once

#include <Eigen/Core>

#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/workspace.hpp"
#include "core/model/model.hpp"

namespace gaitopt {

// d tau / d x and d tau / d xd at (q, qd, qdd), with gravity unless `flags` (forwardPass's)
// leave kGravityOffset out, into ws.dtau_dstate (nq x 2 nq: the first nq columns w.r.t. x,
// the next nq w.r.t. xd). When contact >= 0 the contact force (contact_dim values, world axes
// [N]) is held fixed, as in rneaPass.
const Eigen::MatrixXd& rneaDerivatives(const Model& model, Workspace& ws,
                                       const Eigen::Ref<const Eigen::VectorXd>& q,
                                       const Eigen::Ref<const Eigen::VectorXd>& qd,
                                       const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                       int contact = -1, const double* contact_force = nullptr,
                                       unsigned flags = kGravityOffset);

// The same at the world placements already in ws.tree (a pass with kWorldPlacements at q, or
// the support state's completion, left them there): the dynamics that need the derivatives
// have just made that pass.
const Eigen::MatrixXd& rneaDerivativesFromPlacements(const Model& model, Workspace& ws,
                                                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                                                     const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                                     int contact = -1,
                                                     const double* contact_force = nullptr,
                                                     unsigned flags = kGravityOffset);

// After rneaDerivatives (or rneaDerivativesFromPlacements) at (q, qd, qdd): the derivatives of
// the world velocity and classical acceleration of contact point `contact` w.r.t. (q, qd), at
// fixed qdd, from the same pass's terms, into ws.dvc_dstate and ws.dac_dstate (contact_dim x
// 2 nq each; d velocity / d qd is the contact Jacobian).
void contactMotionDerivatives(const Model& model, Workspace& ws, int contact);

// The same by forward-mode differentiation of rneaPass, in chunks of kDualDirections.
const Eigen::MatrixXd& rneaDerivativesAD(const Model& model, Workspace& ws,
                                         const Eigen::Ref<const Eigen::VectorXd>& q,
                                         const Eigen::Ref<const Eigen::VectorXd>& qd,
                                         const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                         int contact = -1, const double* contact_force = nullptr,
                                         unsigned flags = kGravityOffset);

}  // namespace gaitopt
