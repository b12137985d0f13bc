// Composite rigid body algorithm: the joint-space inertia matrix H(x) of eq. 1.
#pragma once

#include <Eigen/Core>

#include "core/dynamics/workspace.hpp"
#include "core/model/model.hpp"

namespace gaitopt {

// H(q) (nq x nq, symmetric positive definite away from Euler-angle singularities) into ws.H;
// also leaves the body placements at q in ws.tree. Kinetic energy is xd^T H xd / 2.
const Eigen::MatrixXd& crba(const Model& model, Workspace& ws,
                            const Eigen::Ref<const Eigen::VectorXd>& q);

}  // namespace gaitopt
