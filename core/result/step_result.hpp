// One solved running step as plain data: the step densely sampled in
// real time t in [0, T], the impact at t = T, the actuator metrics and the physical-validity
// report. Computed from the problem and a solution by sampleStep (core/result/step_sampler).
// SI units and radians throughout; world x forward, y left, z up; the stance foot at the origin
// in support, the landing foot lands at (S, L, 0) at t = T (planar: (S, 0)).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace gaitopt {

enum class StepPhase { kSupport, kFlight };

// One sample of the step. In support the base position follows from the fixed stance foot.
struct StepSample {
  double t = 0.0;  // [s], 0 just after landing, T just before the next landing
  StepPhase phase = StepPhase::kSupport;
  Eigen::VectorXd q;      // all nq coordinates x: the joints, then the base (planar: base_pitch
                          // [rad], base_x, base_z [m]; free: base_yaw, base_pitch, base_roll
                          // [rad], base_x, base_y, base_z [m])
  Eigen::VectorXd qd;     // d q / dt [rad/s, m/s] (Euler-angle rates on a free base)
  Eigen::VectorXd qdd;    // d2 q / dt2, the dynamics at (q, qd, tau), never interpolated
  Eigen::VectorXd tau;    // actuated joint torques (N) [N m]
  Eigen::VectorXd power;  // per actuated joint: qd_j tau_j [W]
  // Support only: the ground's force on the stance foot in world axes, [fx, fz] planar or
  // [fx, fy, fz] free [N], so that H qdd + b = S^T tau + J_c^T grf. Empty in flight.
  Eigen::VectorXd grf;
};

// The perfectly inelastic landing at t = T, in this step's labels (before the left/right swap).
struct StepImpact {
  Eigen::VectorXd pre_qd;      // nq, just before landing
  Eigen::VectorXd post_qd;     // nq, just after (landing foot at rest)
  Eigen::VectorXd impulse;     // [Fx, (Fy,) Fz] of the ground on the landing foot [N s]
  double energy_loss_J = 0.0;  // KE(pre) - KE(post) >= 0
};

// Per actuated joint, over the returned samples of this step.
struct JointMetrics {
  std::string joint;
  double peak_velocity = 0.0;        // max |qd| [rad/s]
  double peak_torque = 0.0;          // max |tau| [N m]
  double peak_power_positive = 0.0;  // max(0, max power) [W]
  double peak_power_negative = 0.0;  // min(0, min power) [W] (Table 2 writes it negative)
  double mean_power = 0.0;           // (1/T) int power dt [W]
};

struct StepMetrics {
  double energy_J = 0.0;             // int sum of joint power dt, regeneration counted (eq. 9)
  double mean_power_W = 0.0;         // E / T
  double cost_of_transport = 0.0;    // E / (m g S)
  double impact_loss_J = 0.0;        // = StepImpact::energy_loss_J
  double abs_work_J = 0.0;           // int sum |joint power| dt: the scale for energy tolerances
  std::vector<JointMetrics> joints;  // this step, actuated joints in order
  // The reference's Table 2, in actuated order like `joints`: entry j is joint j's figures
  // averaged with its mirror joint's (over two steps each actuator plays both legs' parts),
  // named "joint/mirror" ("right_hip/left_hip"), or just the joint's name when it mirrors to
  // itself. Peaks are averaged too; the peak over two steps is the larger of the pair's in
  // `joints`.
  std::vector<JointMetrics> left_right_mean;
};

// One physical-validity quantity: its worst value over the step and where.
struct ValidityCheck {
  std::string name;  // e.g. "min_normal_force_N"
  double worst = 0.0;
  double t = 0.0;      // [s] of the worst sample
  double limit = 0.0;  // the bound it is held to
  bool ok = true;
  std::string detail;  // e.g. the joint or foot concerned
};

struct StepValidity {
  // min normal GRF in support (>= 0), max |f_t| / fz in support (<= friction limit), min
  // swing-foot height in support and min foot heights in flight (>= 0), joint torques,
  // velocities and positions against the URDF limits.
  std::vector<ValidityCheck> checks;
  bool ok() const {
    for (const ValidityCheck& c : checks)
      if (!c.ok) return false;
    return true;
  }
};

struct StepResult {
  double stride = 0.0;         // S [m]
  double period = 0.0;         // T [s]
  double support_ratio = 0.0;  // alpha
  double takeoff_time = 0.0;   // alpha T [s]
  // Support samples (t from 0 to alpha T), then flight samples (alpha T to T); the take-off
  // instant appears twice, as the last support and the first flight sample.
  std::vector<StepSample> samples;
  StepImpact impact;
  StepMetrics metrics;
  StepValidity validity;
};

}  // namespace gaitopt
