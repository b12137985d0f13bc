// Exact partial derivatives of inverse dynamics, by forward-mode differentiation of the same
// recursive Newton-Euler pass (core/dynamics/rnea.hpp) in chunks of kDualDirections.
#pragma once

#include <Eigen/Core>

#include "core/dynamics/workspace.hpp"
#include "core/model/model.hpp"

namespace gaitopt {

// d tau / d x and d tau / d xd at (q, qd, qdd), with gravity, into ws.dtau_dstate
// (nq x 2 nq: the first nq columns w.r.t. x, the next nq w.r.t. xd). When contact >= 0 the
// contact force (contact_dim values, world axes [N]) is held fixed, as in rneaPass.
const Eigen::MatrixXd& rneaDerivatives(const Model& model, Workspace& ws,
                                       const Eigen::Ref<const Eigen::VectorXd>& q,
                                       const Eigen::Ref<const Eigen::VectorXd>& qd,
                                       const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                       int contact = -1, const double* contact_force = nullptr);

}  // namespace gaitopt
