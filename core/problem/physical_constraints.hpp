// The physical-validity conditions a step can be held to as constraints (the reference applies
// none of them): each switched on per job, enforced by a penalty on its violation.
#pragma once

#include "core/model/model.hpp"

namespace gaitopt {

struct PhysicalConstraints {
  bool normal_force = false;  // the ground's normal force on the stance foot >= 0 in support
  // |f_t| <= friction_coefficient fz in support: the tangential force |fx| (planar) or
  // sqrt(fx^2 + fy^2) (free base: the circular cone)
  bool friction = false;
  bool foot_clearance = false;        // swing foot height >= 0 in support, both feet >= 0 in flight
  bool torque_limits = false;         // |tau_j| <= the URDF effort limit (joints that give one)
  bool velocity_limits = false;       // |qd_j| <= the URDF velocity limit (joints that give one)
  bool joint_limits = false;          // lower_j <= theta_j <= upper_j, the URDF position limits
  double friction_coefficient = 1.0;  // mu of the friction cone
  // Weight of the squared violations' integral [W = J/s]. Each violation is made
  // dimensionless first, so one weight fits all kinds: forces by the robot's weight m |g|,
  // heights by the leg length (the stance foot's depth below the base at zero coordinates),
  // torques by the joint's effort limit, rates by its velocity limit, positions by the joint's
  // range (exact definitions in core/problem/physical_penalty.hpp). At 1e3 W a 10 % violation held
  // for 0.1 s costs 1 J.
  double weight = 1e3;
  // A quadratic penalty leaves violations of order 1 / weight. The bounds are tightened by this
  // fraction (in the dimensionless units above: 0.05 is 5 % of an effort or velocity limit, 5 %
  // of m |g| of force, 5 % of the leg length of swing-foot clearance in support), so that the
  // true bounds hold (5 % of a joint's range for its position). Flight foot heights keep their
  // bound 0: the feet touch the ground at take-off and at landing.
  double margin = 0.0;

  bool any() const {
    return normal_force || friction || foot_clearance || torque_limits || velocity_limits ||
           joint_limits;
  }
};

// Throws ProblemError naming the first setting out of range: friction_coefficient and weight
// finite and > 0, margin in [0, 1), and a limit switched on that no actuated joint of `model`
// gives (it would silently constrain nothing).
void validatePhysicalConstraints(const PhysicalConstraints& constraints, const Model& model);

}  // namespace gaitopt
