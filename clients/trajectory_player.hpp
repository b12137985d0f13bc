// Joint set-points from a gait trajectory, step after step: the controller-side replay of one
// periodic step (a gaitopt::GaitTrajectory) as a gait of many.
//
// Within a step, positions and velocities of the actuated joints are interpolated between the
// samples by cubic Hermite polynomials on q and qd (C1 within each phase). At each step
// boundary the legs swap roles: step k plays the reflected step when k is odd, each
// left/right joint pair of the mirror map exchanged and the mirror_negate joints negated, since
// the periodic step ends with the reflection (eq. 22 in 3D). Positions are continuous across a
// boundary because the solved step is periodic (q(0) = Reflect(q(T))); velocities jump there,
// as the landing impact makes them.
#pragma once

#include <string>
#include <vector>

#include "gaitopt.h"

namespace gaitopt::clients {

struct SetPoint {
  double time = 0.0;  // [s] since the start of step 0
  int step = 0;
  const char* stance = "";       // this step's support foot: "left" | "right"
  std::vector<double> position;  // actuated joints, in actuated_joint_names order [rad]
  std::vector<double> velocity;  // [rad/s]
};

class TrajectoryPlayer {
 public:
  // Throws std::invalid_argument for a trajectory without samples, a non-positive period, or a
  // mirror pair or negated joint naming a joint that is not actuated.
  explicit TrajectoryPlayer(const gaitopt::GaitTrajectory& trajectory);

  // The set-point at `time` >= 0 [s], into `sp`: its vectors are sized on the first call and
  // reused after, so a controller's loop at 1 kHz allocates nothing.
  void at(double time, SetPoint& sp) const;
  double period() const { return period_; }
  const std::vector<std::string>& joints() const { return joints_; }

 private:
  double period_;
  std::string stance_;
  std::vector<std::string> joints_;
  std::vector<int> mirror_;   // actuated index -> its mirror joint's index
  std::vector<double> sign_;  // -1 for the joints the reflection negates
  std::vector<double> t_;
  std::vector<std::vector<double>> q_, qd_;  // actuated joints per sample
};

}  // namespace gaitopt::clients
