// Composite rigid body algorithm: the joint-space inertia matrix H(x) of eq. 1.
#pragma once

#include <Eigen/Core>

#include "core/dynamics/workspace.hpp"
#include "core/model/model.hpp"

namespace gaitopt {

// H(q) (nq x nq, symmetric positive definite away from Euler-angle singularities) into ws.H;
// leaves the placements of the bodies in their parents at q in ws.tree. Kinetic energy is xd^T H xd
// / 2.
const Eigen::MatrixXd& crba(const Model& model, Workspace& ws,
                            const Eigen::Ref<const Eigen::VectorXd>& q);

// H at the placements already in ws.tree (after any forward pass at the same q), into ws.H:
// lets forward dynamics share one pass between H and the bias.
const Eigen::MatrixXd& crbaFromPlacements(const Model& model, Workspace& ws);

}  // namespace gaitopt
