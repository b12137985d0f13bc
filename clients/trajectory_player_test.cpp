#include "clients/trajectory_player.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace gaitopt::clients {
namespace {

// A periodic step by construction: left hip a cos(pi t / T), right hip the opposite, so that
// q(0) = K q(T) with K the left/right swap; knees likewise. Samples every 5 ms, take-off twice.
gaitopt::GaitTrajectory periodicStep() {
  gaitopt::GaitTrajectory g;
  g.period(0.5);
  g.stance("left");
  g.actuated_joint_names({"left_hip", "left_knee", "right_hip", "right_knee"});
  g.coordinate_names(
      {"left_hip", "left_knee", "right_hip", "right_knee", "base_pitch", "base_x", "base_z"});
  gaitopt::MirrorPair hip, knee;
  hip.left("left_hip");
  hip.right("right_hip");
  knee.left("left_knee");
  knee.right("right_knee");
  g.mirror({hip, knee});
  const double T = 0.5, w = M_PI / T;
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.005 * k;
    for (int copy = 0; copy < (k == 60 ? 2 : 1); ++copy) {
      gaitopt::TrajectorySample s;
      s.t(t);
      s.phase(k < 60 || (k == 60 && copy == 0) ? gaitopt::SUPPORT : gaitopt::FLIGHT);
      const double c = std::cos(w * t), sn = std::sin(w * t);
      s.q({0.4 * c, 0.3 + 0.2 * c, -0.4 * c, 0.3 - 0.2 * c, 0.0, 0.0, 0.6});
      s.qd({-0.4 * w * sn, -0.2 * w * sn, 0.4 * w * sn, 0.2 * w * sn, 0.0, 1.0, 0.0});
      g.samples().push_back(s);
    }
  }
  return g;
}

TEST(TrajectoryPlayer, HermiteInterpolationIsAccurateBetweenSamples) {
  const TrajectoryPlayer player(periodicStep());
  const double w = M_PI / 0.5;
  for (double t = 0.0; t < 0.5; t += 0.0013) {
    const SetPoint sp = player.at(t);
    EXPECT_NEAR(sp.position[0], 0.4 * std::cos(w * t), 1e-8) << t;
    EXPECT_NEAR(sp.velocity[0], -0.4 * w * std::sin(w * t), 1e-5) << t;
    EXPECT_EQ(sp.step, 0);
    EXPECT_EQ(sp.stance, "left");
  }
}

TEST(TrajectoryPlayer, LegsSwapAtEveryStepBoundaryAndPositionsStayContinuous) {
  const TrajectoryPlayer player(periodicStep());
  const SetPoint odd = player.at(0.5 + 0.1);
  const SetPoint even = player.at(0.1);
  EXPECT_EQ(odd.step, 1);
  EXPECT_EQ(odd.stance, "right");
  EXPECT_NEAR(odd.position[0], even.position[2], 1e-12);  // left hip plays the right hip
  EXPECT_NEAR(odd.position[3], even.position[1], 1e-12);
  EXPECT_EQ(player.at(1.0 + 0.1).stance, "left");
  // Streamed at 1 kHz across four boundaries: no position jumps more than the largest
  // velocity times the period of one set-point (a jump at a boundary would be ~0.8 rad).
  const double dt = 1e-3, max_speed = 0.4 * M_PI / 0.5;
  SetPoint last = player.at(0.0);
  for (int k = 1; k <= 2000; ++k) {
    const SetPoint sp = player.at(k * dt);
    for (std::size_t j = 0; j < sp.position.size(); ++j)
      EXPECT_LE(std::abs(sp.position[j] - last.position[j]), 1.01 * max_speed * dt)
          << "joint " << j << " at t = " << k * dt;
    last = sp;
  }
}

TEST(TrajectoryPlayer, BadTrajectoriesAreRejected) {
  gaitopt::GaitTrajectory g = periodicStep();
  g.mirror()[0].left("tail");
  EXPECT_THROW(TrajectoryPlayer{g}, std::invalid_argument);
  g = periodicStep();
  g.period(0.0);
  EXPECT_THROW(TrajectoryPlayer{g}, std::invalid_argument);
  g = periodicStep();
  g.samples().resize(1);
  EXPECT_THROW(TrajectoryPlayer{g}, std::invalid_argument);
}

}  // namespace
}  // namespace gaitopt::clients
