// The penalty that holds a step to the physical-validity conditions of PhysicalConstraints
// (core/problem/physical_constraints.hpp), as a running cost on the reflected time with its
// exact gradients; the adjoint solver adds it to the running cost of eq. 13 (its partials enter
// the costate equation and the control-gradient quadratures as those of f0 do, eq. 30-34).
//
// P = weight * int_0^T sum_k max(0, g_k)^2 dt over the step [J]. On tau in [0, 1] the support
// phase's integrand is multiplied by its duration alpha T, the flight phase's by (1 - alpha) T,
// as in running_cost.cpp. Each violation g_k is dimensionless (its scale in brackets), so one
// weight [W = J/s per unit squared relative violation] fits every kind:
//  - normal_force (support): g = -fz / (m g) [the robot's weight m |gravity|], fz the ground's
//    normal (world z) force on the stance foot, SupportDynamics::grf.
//  - friction (support): planar, two terms g = (fx - mu fz) / (m g) and
//    g = (-fx - mu fz) / (m g): |fx| <= mu fz without the kink of |.| (each max(0, .)^2 is
//    C1); free base, the circular cone g = (sqrt(fx^2 + fy^2 + d^2) - mu fz) / (m g) with
//    d = 1e-3 m g, smooth at f_t = 0 and tighter than the cone by at most d.
//  - foot_clearance: support: g = -z_landing / l, the height of the landing (swing) foot in
//    the full configuration with the base position eliminated (completeSupportState); flight:
//    g = -z_c / l for the stance and the landing foot, at x_f. l [m] is the leg length: the
//    stance foot's depth below the base at zero coordinates (as GaitSolverOptions'
//    control scale), 1 m if that is below 1 mm. No slack: the landing foot is at z = 0 at
//    t = T by construction, where max(0, -z)^2 = 0 anyway.
//  - torque_limits, per actuated joint j with a URDF effort e_j > 0, both phases:
//    g = n_j / e_j - 1 and g = -n_j / e_j - 1 (n the hybrid dynamics' torques).
//  - velocity_limits, per actuated joint j with a URDF velocity limit w_j > 0, both phases:
//    g = theta_d_j / w_j - 1 and g = -theta_d_j / w_j - 1.
//  - joint_limits, per actuated joint j with URDF position limits lower_j < upper_j, both
//    phases: g = (theta_j - upper_j) / r_j and g = (lower_j - theta_j) / r_j, r_j the range.
// For example, at the default weight 1e3 W a 10 % violation held for 0.1 s costs 1 J.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/problem/gait_problem.hpp"
#include "core/problem/physical_constraints.hpp"
#include "core/problem/problem_workspace.hpp"

namespace gaitopt {

// One per thread (it keeps scratch): the scales and the limited joints are found once.
class PhysicalPenalty {
 public:
  PhysicalPenalty(const GaitProblem& problem, const PhysicalConstraints& constraints);

  const GaitProblem& problem() const { return problem_; }
  const PhysicalConstraints& constraints() const { return constraints_; }
  bool active() const { return constraints_.any(); }
  double forceScale() const { return force_scale_; }    // m |gravity| [N]
  double heightScale() const { return height_scale_; }  // l [m]

  // The integrand of P per unit tau [W s = J per unit tau] at state z (nz), the torques and
  // the ground force from ws (phaseDynamics at (z, v), core/problem/bolza_dynamics.hpp, with
  // derivatives when gradients are asked for), into `value`; with non-null outputs also its
  // gradients w.r.t. z (nz, alpha included) and the controls v (2N). Uses ws.dynamics as
  // scratch. Returns false when a value is not finite. Allocates nothing. Over `phases` only:
  // the share of each phase.
  [[nodiscard]] bool integrand(ProblemWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& z,
                               double& value, Eigen::VectorXd* dz, Eigen::VectorXd* dv,
                               Phases phases = Phases::kBoth);

 private:
  struct Limit {
    int joint;     // index into theta
    double bound;  // e_j [N m or N] or w_j [rad/s or m/s]
  };
  struct Range {
    int joint;     // index into theta
    double lower;  // [rad or m]
    double upper;
  };

  GaitProblem problem_;
  PhysicalConstraints constraints_;
  double force_scale_ = 1.0;
  double height_scale_ = 1.0;
  int normal_row_ = 0;             // the grf row along world z
  std::vector<int> tangent_rows_;  // the other grf rows
  std::vector<Limit> efforts_, velocities_;
  std::vector<Range> ranges_;
  Eigen::VectorXd q_, qd_;         // the full support state (nq)
  Eigen::MatrixXd stance_jc_;      // the stance foot's Jacobian (contact_dim x nq)
  Eigen::RowVectorXd height_dxs_;  // d z_landing / d x_s in support (ns)
};

}  // namespace gaitopt
