#include "clients/trajectory_player.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

// Counts this binary's operator new calls, for the allocation test below.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace gaitopt::clients {
namespace {

SetPoint at(const TrajectoryPlayer& player, double t) {
  SetPoint sp;
  player.at(t, sp);
  return sp;
}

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
    const SetPoint sp = at(player, t);
    EXPECT_NEAR(sp.position[0], 0.4 * std::cos(w * t), 1e-8) << t;
    EXPECT_NEAR(sp.velocity[0], -0.4 * w * std::sin(w * t), 1e-5) << t;
    EXPECT_EQ(sp.step, 0);
    EXPECT_STREQ(sp.stance, "left");
  }
}

TEST(TrajectoryPlayer, LegsSwapAtEveryStepBoundaryAndPositionsStayContinuous) {
  const TrajectoryPlayer player(periodicStep());
  const SetPoint odd = at(player, 0.5 + 0.1);
  const SetPoint even = at(player, 0.1);
  EXPECT_EQ(odd.step, 1);
  EXPECT_STREQ(odd.stance, "right");
  EXPECT_NEAR(odd.position[0], even.position[2], 1e-12);  // left hip plays the right hip
  EXPECT_NEAR(odd.position[3], even.position[1], 1e-12);
  EXPECT_STREQ(at(player, 1.0 + 0.1).stance, "left");
  // Streamed at 1 kHz across four boundaries: no position jumps more than the largest
  // velocity times the period of one set-point (a jump at a boundary would be ~0.8 rad).
  const double dt = 1e-3, max_speed = 0.4 * M_PI / 0.5;
  SetPoint last = at(player, 0.0);
  for (int k = 1; k <= 2000; ++k) {
    const SetPoint sp = at(player, k * dt);
    for (std::size_t j = 0; j < sp.position.size(); ++j)
      EXPECT_LE(std::abs(sp.position[j] - last.position[j]), 1.01 * max_speed * dt)
          << "joint " << j << " at t = " << k * dt;
    last = sp;
  }
}

// The controller's loop: after the first call sized the set-point, no call allocates.
TEST(TrajectoryPlayer, StreamingSetPointsAllocatesNothing) {
  const TrajectoryPlayer player(periodicStep());
  SetPoint sp;
  player.at(0.0, sp);
  const long before = g_allocations.load();
  ::operator delete(::operator new(8));  // the counter counts, or this test could not fail
  ASSERT_EQ(g_allocations.load(), before + 1);
  for (int k = 0; k < 4000; ++k) player.at(k * 1e-3, sp);
  EXPECT_EQ(g_allocations.load(), before + 1);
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
