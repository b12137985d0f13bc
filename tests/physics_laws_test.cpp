// Conservation laws of the equations of motion, integrated by SUNDIALS CVODES (an independent,
// error-controlled integrator; tests/support/cvodes_integrator.hpp) from random initial states
// of both bundled models:
//  - flight, zero torque: total energy conserved, angular momentum about the centre of mass
//    constant, linear momentum p(t) = p(0) + m g t, centre of mass on its parabola;
//  - flight, constant joint torques: energy changes by exactly the work of the torques, and
//    the momentum laws still hold (joint torques are internal forces);
//  - support, zero torque: the full state (x, xd) integrated with supportForwardDynamics's full
//    accelerations conserves energy, keeps the stance foot at the origin and at rest, and keeps
//    the base where the support state puts it.
//
// Each law is checked at kSamples instants along every trajectory; the largest deviation is
// compared with its tolerance and printed ("[ drift    ]" lines) for the record.
//
// The quantities checked are computed body by body (kineticEnergy, potentialEnergy, momentum
// sum over the bodies after forward kinematics), independently of the CRBA/RNEA/contact-solve
// path that produces the accelerations, so an error in that path shows as a violated law.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/crba.hpp"
#include "core/dynamics/energy.hpp"
#include "core/dynamics/flight_dynamics.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/support_dynamics.hpp"
#include "tests/support/cvodes_integrator.hpp"
#include "tests/support/test_models.hpp"

namespace gaitopt {
namespace {

constexpr double kFlightDuration = 0.5;  // [s]
// Short enough that no random support state falls far (the support dynamics has no singularity
// of its own, but long falls mean fast, large motions and a base pitch near the Euler limit).
constexpr double kSupportDuration = 0.25;  // [s]
constexpr int kSamples = 10;               // instants checked per trajectory, evenly spaced
constexpr unsigned kSeeds[] = {11, 12, 13, 14, 15, 16};
// Torques of the actuated flight: n_j = H_jj(x0) a_j with a_j uniform in +-kJointAcceleration,
// so that every joint, light ankles as heavy hips, starts with an acceleration of that order.
constexpr double kJointAcceleration = 5.0;  // [rad/s^2]

// Tolerances. CVODES runs at rtol = atol = 1e-12; its global error over these trajectories
// (100 to 1100 steps) is measured at 1e-12 to 1e-11 relative to each quantity's scale. Each
// tolerance is 5x or more the largest deviation measured over all seeds, both models and
// (energy) both tests, and still orders of magnitude below what a dynamics error of 1e-6
// relative gives: e.g. a spurious 1e-6 m/s^2 on the base's vertical acceleration changes p by
// 3e-5 kg m/s, the centre of mass by 1e-7 m and the energy by ~1e-5 J within 0.5 s.
//
// Energies are hundreds of joules: kinetic up to ~300 J (velocities of 2 per second), potential
// |m g z| up to ~600 J (|z| <= 1 m, 60 kg), torque work up to ~100 J. Measured: <= 1.5e-9 J in
// flight and support without torque, <= 6e-9 J with torque (more steps), so 3e-8 J, i.e.
// about 5e-11 of the energy scale.
constexpr double kEnergyTolerance = 3e-8;  // [J]
// Angular momentum about the centre of mass: a few kg m^2/s (inertia ~1-5 kg m^2 at ~2 rad/s).
// Measured <= 1.5e-10 kg m^2/s without torque, <= 1.0e-9 with torque.
constexpr double kAngularMomentumTolerance = 5e-9;  // [kg m^2/s]
// Linear momentum: ~100 kg m/s (60 kg at ~2 m/s) plus m g t ~ 300 kg m/s. Measured <= 2.5e-9.
constexpr double kLinearMomentumTolerance = 2e-8;  // [kg m/s]
// Centre of mass against c0 + v0 t + g t^2 / 2 over about a metre of travel. Measured
// <= 1.2e-11 m.
constexpr double kComTolerance = 1e-10;  // [m]
// Stance foot and base position: the base translations are the first joints of the tree, so
// foot = h(x_s) + p and the foot's offset is minus the base's error to round-off; both measure
// the drift of the integrated p from -h(x_s). Measured <= 8e-12 m and <= 7e-11 m/s.
constexpr double kFootPositionTolerance = 5e-11;  // [m]
constexpr double kFootVelocityTolerance = 5e-10;  // [m/s]
// Preconditions: a free base's ZYX Euler angles must stay away from pitch = +-pi/2, where H is
// singular. Checked, not assumed: a failure here asks for another seed, not a fix of the core.
constexpr double kMinCosPitch = 0.3;

testing::CvodesOptions integratorOptions() {
  testing::CvodesOptions options;
  options.method = testing::CvodesOptions::Method::kAdams;  // smooth, non-stiff mechanics
  options.rtol = 1e-12;
  options.atol = 1e-12;
  options.max_steps = 200'000;
  return options;
}

double totalEnergy(const Model& model, Workspace& ws, const Eigen::VectorXd& x,
                   const Eigen::VectorXd& xd) {
  return kineticEnergy(model, ws, x, xd) + potentialEnergy(model, ws, x);
}

// Components of the angular momentum about the centre of mass that no constraint force can
// change: all three on a free base; on a planar base only the pitch axis (world y), since the
// virtual planar joints may exert roll and yaw reaction torques on the robot.
std::vector<int> conservedAngularAxes(const Model& model) {
  if (model.base == FloatingBase::kPlanar) return {1};
  return {0, 1, 2};
}

// Largest magnitude among the constrained world axes of a contact (Model::contactAxis): a planar
// foot keeps whatever lateral offset its leg has.
double largestConstrained(const Model& model, const Eigen::Vector3d& w) {
  double largest = 0.0;
  for (int r = 0; r < model.contact_dim(); ++r) {
    largest = std::max(largest, std::abs(w(model.contactAxis(r))));
  }
  return largest;
}

void assertAwayFromEulerSingularity(const Model& model, const Eigen::VectorXd& x) {
  if (model.base != FloatingBase::kFree) return;
  const double pitch = x(model.coordinateIndex("base_pitch"));
  ASSERT_GT(std::cos(pitch), kMinCosPitch)
      << "precondition: the trajectory reached base_pitch = " << pitch
      << " rad, near the Euler singularity; choose another seed";
}

// Largest deviations from the flight laws over a trajectory.
struct FlightDrift {
  double energy = 0.0;   // |E(t) - E(0) - W(t)| [J], W the work of the joint torques
  double angular = 0.0;  // |L_com(t) - L_com(0)| [kg m^2/s]
  double linear = 0.0;   // |p(t) - p(0) - m g t| [kg m/s]
  double com = 0.0;      // |c(t) - c(0) - v(0) t - g t^2 / 2| [m]
  double work = 0.0;     // |W| at the end [J]
};

// Flight from a random state of `seed`, with no torque or (actuated) constant joint torques
// n_j = H_jj(x0) a_j (see kJointAcceleration). Integrates (x, xd, W), dW/dt = n . theta_d.
FlightDrift flightDrift(const Model& model, unsigned seed, bool actuated) {
  const int nq = model.nq;
  const int na = model.n_actuated;
  Workspace ws(model);
  FlightDynamics flight(model);
  std::mt19937 rng(seed);
  const Eigen::VectorXd x0 = testing::randomCoordinates(model, rng);
  const Eigen::VectorXd xd0 = testing::randomVelocities(model, rng);
  Eigen::VectorXd n = Eigen::VectorXd::Zero(na);
  if (actuated) {
    n = crba(model, ws, x0)
            .diagonal()
            .head(na)
            .cwiseProduct(testing::randomVector(na, kJointAcceleration, rng));
  }

  testing::CvodesIntegrator integrator(
      2 * nq + 1,
      [&](double, const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> ydot) {
        EXPECT_TRUE(flightForwardDynamics(model, ws, y.head(nq), y.segment(nq, nq), n, flight));
        ydot.head(nq) = y.segment(nq, nq);
        ydot.segment(nq, nq) = flight.xdd;
        ydot(2 * nq) = n.dot(y.segment(nq, na));
      },
      integratorOptions());
  Eigen::VectorXd y0(2 * nq + 1);
  y0 << x0, xd0, 0.0;
  integrator.reset(0.0, y0);

  const double m = model.total_mass;
  const Eigen::Vector3d g = model.gravity_W;
  const double E0 = totalEnergy(model, ws, x0, xd0);
  const Momentum h0 = momentum(model, ws, x0, xd0);
  const Eigen::Vector3d L0 = h0.angularAbout(h0.com_W);
  const std::vector<int> axes = conservedAngularAxes(model);

  FlightDrift drift;
  for (int k = 1; k <= kSamples; ++k) {
    const double t = kFlightDuration * k / kSamples;
    const Eigen::VectorXd y = integrator.integrateTo(t);
    const Eigen::VectorXd x = y.head(nq);
    const Eigen::VectorXd xd = y.segment(nq, nq);
    assertAwayFromEulerSingularity(model, x);
    if (::testing::Test::HasFatalFailure()) return drift;

    const double E = totalEnergy(model, ws, x, xd);
    const Momentum h = momentum(model, ws, x, xd);
    const Eigen::Vector3d dL = h.angularAbout(h.com_W) - L0;
    const Eigen::Vector3d dp = h.linear_W - h0.linear_W - m * g * t;
    const Eigen::Vector3d dc = h.com_W - (h0.com_W + h0.linear_W / m * t + 0.5 * g * t * t);
    drift.energy = std::max(drift.energy, std::abs(E - E0 - y(2 * nq)));
    for (int a : axes) drift.angular = std::max(drift.angular, std::abs(dL(a)));
    drift.linear = std::max(drift.linear, dp.cwiseAbs().maxCoeff());
    drift.com = std::max(drift.com, dc.cwiseAbs().maxCoeff());
    drift.work = std::abs(y(2 * nq));
  }
  const testing::CvodesStats stats = integrator.stats();
  std::printf(
      "[ drift    ] %s flight seed %u%s: E0 %.1f J, W %.1f J | energy %.2e J, L_com %.2e kg m^2/s, "
      "p %.2e kg m/s, com %.2e m (%ld steps, %ld rhs)\n",
      model.name.c_str(), seed, actuated ? " torque" : "", E0, drift.work, drift.energy,
      drift.angular, drift.linear, drift.com, stats.steps, stats.rhs_evals);
  return drift;
}

void expectFlightLaws(const FlightDrift& drift) {
  EXPECT_LT(drift.energy, kEnergyTolerance)
      << "energy not conserved (net of the torques' work): drift " << drift.energy << " J";
  EXPECT_LT(drift.angular, kAngularMomentumTolerance)
      << "angular momentum about the centre of mass not constant: drift " << drift.angular
      << " kg m^2/s";
  EXPECT_LT(drift.linear, kLinearMomentumTolerance)
      << "linear momentum off p(0) + m g t by " << drift.linear << " kg m/s";
  EXPECT_LT(drift.com, kComTolerance) << "centre of mass off its parabola by " << drift.com << " m";
}

// Largest deviations from the support laws over a trajectory.
struct SupportDrift {
  double energy = 0.0;         // |E(t) - E(0)| [J]
  double foot_position = 0.0;  // stance foot from the origin, constrained axes [m]
  double foot_velocity = 0.0;  // [m/s]
  double base_position = 0.0;  // integrated base position minus the one x_s implies [m]
  double base_velocity = 0.0;  // [m/s]
};

// Support on `stance` with zero torque from a random support state of `seed`: integrates the
// full state (x, xd) (2 nq) with the full accelerations of supportForwardDynamics evaluated at
// (x, xd).head(n_support).
SupportDrift supportDrift(const Model& model, unsigned seed, int stance) {
  const int nq = model.nq;
  const int ns = model.n_support();
  const int np = model.n_position;
  Workspace ws(model);
  SupportDynamics support(model);
  const Eigen::VectorXd zero_torque = Eigen::VectorXd::Zero(model.n_actuated);
  std::mt19937 rng(seed);
  const Eigen::VectorXd xs0 = testing::randomCoordinates(model, rng).head(ns);
  const Eigen::VectorXd xsd0 = testing::randomVelocities(model, rng).head(ns);
  EXPECT_TRUE(supportForwardDynamics(model, ws, stance, xs0, xsd0, zero_torque, support));
  const Eigen::VectorXd x0 = support.x;
  const Eigen::VectorXd xd0 = support.xd;

  testing::CvodesIntegrator integrator(
      2 * nq,
      [&](double, const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> ydot) {
        EXPECT_TRUE(supportForwardDynamics(model, ws, stance, y.head(ns), y.segment(nq, ns),
                                           zero_torque, support));
        ydot.head(nq) = y.segment(nq, nq);
        ydot.tail(nq) = support.xdd;
      },
      integratorOptions());
  Eigen::VectorXd y0(2 * nq);
  y0 << x0, xd0;
  integrator.reset(0.0, y0);
  const double E0 = totalEnergy(model, ws, x0, xd0);

  SupportDrift drift;
  for (int k = 1; k <= kSamples; ++k) {
    const double t = kSupportDuration * k / kSamples;
    const Eigen::VectorXd y = integrator.integrateTo(t);
    const Eigen::VectorXd x = y.head(nq);
    const Eigen::VectorXd xd = y.tail(nq);
    assertAwayFromEulerSingularity(model, x);
    if (::testing::Test::HasFatalFailure()) return drift;

    drift.energy = std::max(drift.energy, std::abs(totalEnergy(model, ws, x, xd) - E0));
    forwardKinematics(model, ws, x, xd);
    const Eigen::Vector3d foot = contactPosition(model, ws.tree, stance);
    const Eigen::Vector3d foot_velocity = contactVelocity(model, ws.tree, stance);
    drift.foot_position = std::max(drift.foot_position, largestConstrained(model, foot));
    drift.foot_velocity = std::max(drift.foot_velocity, largestConstrained(model, foot_velocity));
    EXPECT_TRUE(
        supportForwardDynamics(model, ws, stance, x.head(ns), xd.head(ns), zero_torque, support));
    drift.base_position =
        std::max(drift.base_position, (x.tail(np) - support.x.tail(np)).cwiseAbs().maxCoeff());
    drift.base_velocity =
        std::max(drift.base_velocity, (xd.tail(np) - support.xd.tail(np)).cwiseAbs().maxCoeff());
  }
  const testing::CvodesStats stats = integrator.stats();
  std::printf(
      "[ drift    ] %s support seed %u stance %d: E0 %.1f J | energy %.2e J, foot %.2e m "
      "%.2e m/s, base %.2e m %.2e m/s (%ld steps, %ld rhs)\n",
      model.name.c_str(), seed, stance, E0, drift.energy, drift.foot_position, drift.foot_velocity,
      drift.base_position, drift.base_velocity, stats.steps, stats.rhs_evals);
  return drift;
}

class PhysicsLaws : public ::testing::TestWithParam<testing::ModelFactory> {};

TEST_P(PhysicsLaws, FlightWithoutTorqueConservesEnergyAndMomentum) {
  const auto model = GetParam()();
  for (unsigned seed : kSeeds) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const FlightDrift drift = flightDrift(*model, seed, /*actuated=*/false);
    if (HasFatalFailure()) return;
    expectFlightLaws(drift);
  }
}

TEST_P(PhysicsLaws, FlightWithJointTorquesBalancesWorkAndConservesMomentum) {
  const auto model = GetParam()();
  for (unsigned seed : kSeeds) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const FlightDrift drift = flightDrift(*model, seed, /*actuated=*/true);
    if (HasFatalFailure()) return;
    expectFlightLaws(drift);
    // The torques must do work far beyond the energy tolerance, or the energy balance above
    // would not tell a correct torque mapping from a missing one.
    EXPECT_GT(drift.work, 1e6 * kEnergyTolerance) << "the torques did only " << drift.work << " J";
  }
}

TEST_P(PhysicsLaws, SupportWithoutTorqueConservesEnergyAndHoldsTheFoot) {
  const auto model = GetParam()();
  for (unsigned seed : kSeeds) {
    for (int stance = 0; stance < 2; ++stance) {
      SCOPED_TRACE(::testing::Message() << "seed " << seed << ", stance " << stance);
      const SupportDrift drift = supportDrift(*model, seed, stance);
      if (HasFatalFailure()) return;
      // The ground force does no work on a foot at rest: energy is conserved.
      EXPECT_LT(drift.energy, kEnergyTolerance)
          << "energy not conserved in support: drift " << drift.energy << " J";
      EXPECT_LT(drift.foot_position, kFootPositionTolerance)
          << "stance foot left the origin by " << drift.foot_position << " m";
      EXPECT_LT(drift.foot_velocity, kFootVelocityTolerance)
          << "stance foot moves at " << drift.foot_velocity << " m/s";
      EXPECT_LT(drift.base_position, kFootPositionTolerance)
          << "integrated base position off the support state's by " << drift.base_position << " m";
      EXPECT_LT(drift.base_velocity, kFootVelocityTolerance)
          << "integrated base velocity off the support state's by " << drift.base_velocity
          << " m/s";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, PhysicsLaws, testing::bundledModels(), testing::bundledModelName);

}  // namespace
}  // namespace gaitopt
