// Continuity of the state at take-off (tau = 1, t = alpha T): the support state, completed with
// the base position and velocity the fixed stance foot implies, must equal the flight state.
// The reference penalises the squared residual with a weight W (eq. 20, gradient eq. 44); the
// residual and its Jacobian serve that penalty and the restoration alike.
#pragma once

#include <Eigen/Core>

#include "core/problem/gait_problem.hpp"
#include "core/problem/problem_workspace.hpp"

namespace gaitopt {

// c(z1) = (x_s,full - x_f, xd_s,full - xd_f) (2 nq) at the final state z1 (nz); with dc_dz1
// (2 nq x nz) non-null also its Jacobian.
void takeoffResidual(const GaitProblem& problem, ProblemWorkspace& ws,
                     const Eigen::Ref<const Eigen::VectorXd>& z1, Eigen::Ref<Eigen::VectorXd> c,
                     Eigen::MatrixXd* dc_dz1);

}  // namespace gaitopt
