// The landing conditions (eq. 22-25): the whole initial state z0 of the Bolza problem from the
// independent part z0' = (theta_s(0), phi_s(0), xd_f(0), alpha), and d z0 / d z0' (eq. 43).
#pragma once

#include <Eigen/Core>

#include "core/problem/gait_problem.hpp"
#include "core/problem/problem_workspace.hpp"

namespace gaitopt {

// z0 (nz) from z0' (nz0): the flight configuration at t = T is the reflected support posture
// (eq. 22-23) with the base placed so that the landing foot is at (S, L, 0) (eq. 24); the
// support velocity is the reflected post-impact velocity of a perfectly inelastic landing
// (eq. 25). Reflect is defined in core/problem/gait_problem.hpp.
// With dz0_dz0p (nz x nz0) non-null, also its Jacobian. Returns false when the dynamics fail.
[[nodiscard]] bool landingState(const GaitProblem& problem, ProblemWorkspace& ws,
                                const Eigen::Ref<const Eigen::VectorXd>& z0p,
                                Eigen::Ref<Eigen::VectorXd> z0, Eigen::MatrixXd* dz0_dz0p);

}  // namespace gaitopt
