// Per-thread scratch of the gait problem's functions: the dynamics Workspace and the phase
// results (the hybrid dynamics of core/dynamics/hybrid_dynamics.hpp: the controls are the
// joint accelerations, the torques follow), sized once from a GaitProblem.
#pragma once

#include <Eigen/Core>

#include "core/dynamics/hybrid_dynamics.hpp"
#include "core/dynamics/impact_map.hpp"
#include "core/dynamics/workspace.hpp"
#include "core/problem/gait_problem.hpp"

namespace gaitopt {

struct ProblemWorkspace {
  explicit ProblemWorkspace(const GaitProblem& problem)
      : dynamics(*problem.model),
        support(*problem.model),
        flight(*problem.model),
        impact(*problem.model),
        x(Eigen::VectorXd::Zero(problem.nq)),
        xd(Eigen::VectorXd::Zero(problem.nq)),
        dxf_dxs(Eigen::MatrixXd::Zero(problem.nq, problem.ns)),
        mat(Eigen::MatrixXd::Zero(problem.nq, problem.nq)),
        torque_slope(Eigen::VectorXd::Zero(problem.nv())) {}

  Workspace dynamics;
  // The phases at the (z, v) of the last phaseDynamics call (core/problem/bolza_dynamics.hpp).
  SupportHybrid support;
  FlightHybrid flight;
  ImpactMap impact;
  Eigen::VectorXd x, xd;         // a full state (nq each)
  Eigen::MatrixXd dxf_dxs;       // d x_f(0) / d x_s(0) (nq x ns), K~ of eq. 45
  Eigen::MatrixXd mat;           // (nq x nq)
  Eigen::VectorXd torque_slope;  // an integrand's d / d(n_s, n_f) (2N), for the chain rule
};

}  // namespace gaitopt
