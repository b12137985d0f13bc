// Physical validity of a sampled step (StepResult::validity): the conditions the reference's
// bilateral contact model does not enforce, checked at every sample. Each check reports its
// worst value over the samples, the time of that sample, the bound and whether it holds; every
// number is finite (a result is written as JSON, which has no NaN or infinity).
//
// Checks, in this order (limits in the check's units):
//  - "min_normal_force_N": min of the ground's normal force fz on the stance foot in support;
//    ok when >= 0.
//  - "max_friction_ratio": max |f_t| / fz in support (|f_t| = |fx| planar, sqrt(fx^2 + fy^2)
//    on a free base), over the samples with fz > 0 only: a sample with fz <= 0 has no finite ratio
//    and is left to the normal-force check (the detail gives their number); ok when <= mu.
//  - "min_swing_foot_height_m": min height of the landing foot in support; ok when >= -1e-9.
//  - "min_foot_height_flight_m": min height of both feet in flight, detail the lower foot; ok
//    when >= -(1e-9 + g) m, g the height of the stance foot at take-off in the flight state:
//    zero with exact take-off continuity, in practice the continuity residual (~1e-6 m). The
//    1e-9 m allows for round-off at t = T, where the landing foot is at height 0 by
//    construction (eq. 24).
//  - per actuated joint with a URDF effort limit, "max_abs_joint_torque" [N m or N]: max |tau|
//    over all samples, ok when <= the limit; detail the joint.
//  - per actuated joint with a URDF velocity limit, "max_abs_joint_velocity" [rad/s or m/s]:
//    max |qd|, the same way.
//  - per actuated joint with URDF position limits, "min_joint_position" and
//    "max_joint_position" [rad or m]: the smallest and largest theta_j over all samples, ok when
//    >= lower and <= upper; detail the joint.
//  Joints without a given limit (JointLimits 0) have no torque or velocity check: their peaks
//  are in StepMetrics::joints all the same.
// The limits are those of the check (a min check holds when worst >= limit, a max check when
// worst <= limit); t is the time of the worst sample [s].
#pragma once

#include "core/problem/gait_problem.hpp"
#include "core/result/step_result.hpp"

namespace gaitopt {

// The checks above for `result`'s samples (support samples with their grf, then flight
// samples) on `problem`, with friction coefficient mu >= 0.
StepValidity checkValidity(const GaitProblem& problem, const StepResult& result,
                           double friction_coefficient);

}  // namespace gaitopt
