// The running cost of a step on the reflected time, with its gradients: the integrand whose
// integral over tau in [0, 1] the solver minimises (eq. 13, 18 for the net work), and the
// torque-squared regularisation. The torques are those of the hybrid dynamics at (z, v)
// (ws after phaseDynamics, core/problem/bolza_dynamics.hpp), so the gradients reach z and
// the controls v through them as well.
#pragma once

#include <Eigen/Core>

#include "core/problem/gait_problem.hpp"
#include "core/problem/problem_workspace.hpp"

namespace gaitopt {

enum class CostType {
  kNetWork,        // integral of sum_i theta_d_i n_i dt: regeneration counts (eq. 9) [J]
  kPositiveWork,   // integral of sum_i max(0, theta_d_i n_i) dt, smoothed: no regeneration [J]
  kTorqueSquared,  // integral of |n|^2 dt [N^2 m^2 s]
};

struct CostOptions {
  CostType type = CostType::kNetWork;
  // Positive work: max(0, P) is replaced by (P + sqrt(P^2 + s^2)) / 2, which is smooth, above
  // max(0, P) by at most s / 2 and exact for |P| >> s; s [W] per joint.
  double smoothing_W = 1.0;
};

// The integrand (per unit tau) at state z (nz) with the torques in ws; with non-null outputs
// also its gradients w.r.t. z (nz) and v (2N) (ws then needs the derivatives). The phases weigh
// alpha T and (1 - alpha) T, the lengths of real time one unit of tau stands for. Over
// `phases` only (core/problem/gait_problem.hpp): the share of each phase.
double runningCost(const GaitProblem& problem, const CostOptions& cost, ProblemWorkspace& ws,
                   const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::VectorXd* dz,
                   Eigen::VectorXd* dv, Phases phases = Phases::kBoth);

// rho (|n_s|^2 + |n_f|^2) per unit tau: the torque-squared regularisation, both phases alike
// on the reflected time; gradients as runningCost's.
double torqueRegularisation(const GaitProblem& problem, double rho, ProblemWorkspace& ws,
                            Eigen::VectorXd* dz, Eigen::VectorXd* dv,
                            Phases phases = Phases::kBoth);

}  // namespace gaitopt
