// Checks of a sampled step (core/result/step_result.hpp) against the dynamics core, shared by
// the sampler's test (on a periodic step) and the solvers' integration tests (on optimal
// steps, planar and free base): the equations of motion at every sample, the stance foot
// fixed, take-off continuity, the impact map at t = T, periodicity after the reflection,
// landing at (S, L, 0), the energy balance and the metrics recomputed from the samples. Each
// reports through gtest.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/crba.hpp"
#include "core/dynamics/energy.hpp"
#include "core/dynamics/impact_map.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/rnea.hpp"
#include "core/dynamics/workspace.hpp"
#include "core/result/step_result.hpp"
#include "core/result/step_sampler.hpp"
#include "core/solver/initial_guess.hpp"

namespace gaitopt::testing {

// The controls of V at tau (piecewise linear on uniform nodes), computed here on their own.
inline Eigen::VectorXd controlsAt(const Eigen::MatrixXd& V, double tau) {
  const double s = tau * (V.rows() - 1);
  const int k = std::min(static_cast<int>(std::floor(s)), static_cast<int>(V.rows()) - 2);
  return ((1.0 - (s - k)) * V.row(k) + (s - k) * V.row(k + 1)).transpose();
}

// Index of the last support sample.
inline int lastSupport(const StepResult& r) {
  int k = 0;
  while (k + 1 < static_cast<int>(r.samples.size()) &&
         r.samples[k + 1].phase == StepPhase::kSupport)
    ++k;
  return k;
}

// Trapezoid of f(sample) over the samples in t (the take-off pair is a zero-width interval).
template <typename F>
inline double trapezoid(const StepResult& r, F f) {
  double sum = 0.0;
  for (size_t k = 0; k + 1 < r.samples.size(); ++k)
    sum += 0.5 * (r.samples[k + 1].t - r.samples[k].t) * (f(r.samples[k]) + f(r.samples[k + 1]));
  return sum;
}

inline const ValidityCheck* findCheck(const StepValidity& v, const std::string& name,
                                      const std::string& detail = "") {
  for (const ValidityCheck& c : v.checks)
    if (c.name == name && (detail.empty() || c.detail == detail)) return &c;
  return nullptr;
}

inline bool allFinite(const StepResult& r) {
  bool ok = std::isfinite(r.stride) && std::isfinite(r.period) && std::isfinite(r.support_ratio) &&
            std::isfinite(r.takeoff_time);
  for (const StepSample& s : r.samples)
    ok = ok && std::isfinite(s.t) && s.q.allFinite() && s.qd.allFinite() && s.qdd.allFinite() &&
         s.tau.allFinite() && s.power.allFinite() && s.grf.allFinite();
  ok = ok && r.impact.pre_qd.allFinite() && r.impact.post_qd.allFinite() &&
       r.impact.impulse.allFinite() && std::isfinite(r.impact.energy_loss_J);
  const StepMetrics& m = r.metrics;
  ok = ok && std::isfinite(m.energy_J) && std::isfinite(m.mean_power_W) &&
       std::isfinite(m.cost_of_transport) && std::isfinite(m.impact_loss_J) &&
       std::isfinite(m.abs_work_J);
  for (const auto* list : {&m.joints, &m.left_right_mean})
    for (const JointMetrics& j : *list)
      ok = ok && std::isfinite(j.peak_velocity) && std::isfinite(j.peak_torque) &&
           std::isfinite(j.peak_power_positive) && std::isfinite(j.peak_power_negative) &&
           std::isfinite(j.mean_power);
  for (const ValidityCheck& c : r.validity.checks)
    ok = ok && std::isfinite(c.worst) && std::isfinite(c.t) && std::isfinite(c.limit);
  return ok;
}

// ---- Properties of a sampled step ----

// t[0] = 0, t nondecreasing to T, support then flight, the take-off instant exactly twice,
// >= 100 samples per phase split by alpha, sizes as documented, no NaN anywhere.
inline void checkSampleGrid(const GaitProblem& p, const StepResult& r, int samples) {
  const Model& model = *p.model;
  ASSERT_EQ(static_cast<int>(r.samples.size()), samples);
  const int ks = lastSupport(r);
  const int n_support = ks + 1;
  const int n_flight = samples - n_support;
  EXPECT_EQ(n_support, std::clamp(static_cast<int>(std::lround(samples * r.support_ratio)), 100,
                                  samples - 100));
  EXPECT_GE(n_support, 100);
  EXPECT_GE(n_flight, 100);
  EXPECT_EQ(r.samples.front().t, 0.0);
  EXPECT_EQ(r.samples.back().t, p.period);
  EXPECT_EQ(r.takeoff_time, r.support_ratio * p.period);
  EXPECT_EQ(r.samples[ks].t, r.takeoff_time);
  EXPECT_EQ(r.samples[ks + 1].t, r.takeoff_time);
  for (int k = 0; k < samples; ++k) {
    const StepSample& s = r.samples[k];
    EXPECT_EQ(s.phase, k <= ks ? StepPhase::kSupport : StepPhase::kFlight) << k;
    if (k > 0 && k != ks + 1) {
      EXPECT_LT(r.samples[k - 1].t, s.t) << k;
    }
    EXPECT_EQ(s.q.size(), model.nq);
    EXPECT_EQ(s.qd.size(), model.nq);
    EXPECT_EQ(s.qdd.size(), model.nq);
    EXPECT_EQ(s.tau.size(), model.n_actuated);
    EXPECT_EQ(s.power.size(), model.n_actuated);
    EXPECT_EQ(s.grf.size(), s.phase == StepPhase::kSupport ? model.contact_dim() : 0);
  }
  EXPECT_TRUE(allFinite(r));
}

// H qdd + b = S^T tau + Jc^T grf (support) or S^T tau (flight) at every sample, relative to
// |b| + |S^T tau| (1e-8); in support the stance foot at the origin and at rest (1e-9 m, m/s)
// with zero acceleration (1e-8 m/s^2); the joint accelerations the controls at the sample's
// reflected time and power = qd tau exactly.
inline void checkDynamicsAtSamples(const GaitProblem& p, const GaitSolution& solution,
                                   const StepResult& r) {
  const Model& model = *p.model;
  const int na = model.n_actuated;
  Workspace ws(model);
  const double alpha = r.support_ratio;
  double worst_eom = 0.0, worst_acc = 0.0;
  for (const StepSample& s : r.samples) {
    const bool support = s.phase == StepPhase::kSupport;
    const double tau_reflected =
        support ? s.t / (alpha * p.period) : (p.period - s.t) / ((1.0 - alpha) * p.period);
    const Eigen::VectorXd v = controlsAt(solution.V, std::clamp(tau_reflected, 0.0, 1.0));
    EXPECT_LT((s.qdd.head(na) - (support ? v.head(na) : v.tail(na))).cwiseAbs().maxCoeff(),
              1e-9 * (1.0 + v.cwiseAbs().maxCoeff()))
        << "t = " << s.t;
    EXPECT_TRUE(s.power == s.qd.head(na).cwiseProduct(s.tau)) << "t = " << s.t;

    const Eigen::MatrixXd H = crba(model, ws, s.q);
    const Eigen::VectorXd b = nonLinearEffects(model, ws, s.q, s.qd);
    Eigen::VectorXd generalized = Eigen::VectorXd::Zero(model.nq);
    generalized.head(na) = s.tau;
    Eigen::VectorXd residual = H * s.qdd + b - generalized;
    if (support) {
      forwardKinematics(model, ws, s.q, s.qd, s.qdd);
      residual -= contactJacobian(model, ws, p.stance).transpose() * s.grf;
      EXPECT_LT(contactPosition(model, ws.tree, p.stance).norm(), 1e-9) << "t = " << s.t;
      EXPECT_LT(contactVelocity(model, ws.tree, p.stance).norm(), 1e-9) << "t = " << s.t;
      worst_acc = std::max(worst_acc, contactAcceleration(model, ws.tree, p.stance).norm());
    }
    worst_eom = std::max(worst_eom, residual.norm() / (b.norm() + generalized.norm()));
  }
  EXPECT_LT(worst_eom, 1e-8);
  EXPECT_LT(worst_acc, 1e-8);
  // The controls' ends at the phases' ends: the reflected time runs 0 -> 1 in support (t = 0
  // -> alpha T) and 1 -> 0 in flight (t = alpha T -> T).
  const int ks = lastSupport(r);
  const int M = static_cast<int>(solution.V.rows());
  EXPECT_TRUE(r.samples[0].qdd.head(na) == solution.V.row(0).head(na).transpose());
  EXPECT_TRUE(r.samples[ks].qdd.head(na) == solution.V.row(M - 1).head(na).transpose());
  EXPECT_TRUE(r.samples[ks + 1].qdd.head(na) == solution.V.row(M - 1).tail(na).transpose());
  EXPECT_TRUE(r.samples.back().qdd.head(na) == solution.V.row(0).tail(na).transpose());
}

// qd and qdd are the time derivatives of q and qd in both phases (so the flight phase's
// reflected time is undone with the right sign and scale): central differences at the
// interior samples of each phase, on a fine sampling (h about 20 us). Stencils that straddle
// a control node are left out: the torques' kinks there put a jump into the third derivative
// of q, and the difference of qd would be off by O(h) instead of O(h^2). The remaining error
// is h^2 / 6 times the next derivative (at 500 samples, h = 1 ms, it reaches 1e-3 of the
// peaks: the accelerations change by 1000 rad/s^2 within milliseconds), bounded here by 1e-5
// of the phase's largest |qd| or |qdd|; a wrong sign or a factor alpha would be off by O(1).
inline void checkTimeDerivatives(const StepResult& r, int nodes) {
  const int ks = lastSupport(r);
  const int n = static_cast<int>(r.samples.size());
  const double T = r.period;
  const double alpha = r.support_ratio;
  for (const auto& [first, last] : {std::pair{0, ks}, std::pair{ks + 1, n - 1}}) {
    const bool support = first == 0;
    std::vector<double> node_times;
    for (int k = 0; k < nodes; ++k) {
      const double tau = static_cast<double>(k) / (nodes - 1);
      node_times.push_back(support ? alpha * T * tau : T - (1.0 - alpha) * T * tau);
    }
    double peak_qd = 0.0, peak_qdd = 0.0, err_qd = 0.0, err_qdd = 0.0;
    for (int k = first; k <= last; ++k) {
      peak_qd = std::max(peak_qd, r.samples[k].qd.cwiseAbs().maxCoeff());
      peak_qdd = std::max(peak_qdd, r.samples[k].qdd.cwiseAbs().maxCoeff());
    }
    int used = 0;
    for (int k = first + 1; k < last; ++k) {
      const StepSample& a = r.samples[k - 1];
      const StepSample& b = r.samples[k + 1];
      if (std::any_of(node_times.begin(), node_times.end(),
                      [&](double t) { return a.t < t && t < b.t; }))
        continue;
      ++used;
      const double dt = b.t - a.t;
      err_qd = std::max(err_qd, ((b.q - a.q) / dt - r.samples[k].qd).cwiseAbs().maxCoeff());
      err_qdd = std::max(err_qdd, ((b.qd - a.qd) / dt - r.samples[k].qdd).cwiseAbs().maxCoeff());
    }
    std::printf("%s: %d stencils, qd error %.3e of peak %.3e, qdd error %.3e of peak %.3e\n",
                support ? "support" : "flight", used, err_qd, peak_qd, err_qdd, peak_qdd);
    EXPECT_GT(used, last - first - 2 * nodes);
    EXPECT_LT(err_qd, 1e-5 * peak_qd) << (support ? "support" : "flight");
    EXPECT_LT(err_qdd, 1e-5 * peak_qdd) << (support ? "support" : "flight");
  }
}

// Reflect of the result format (docs/results.md), built here from the coordinate names on its
// own: joints swapped by the mirror map and negated where the problem negates them,
// base_x -> base_x - S, base_y -> -(base_y - L), base_yaw and base_roll negated; with
// `shift` false (velocities) the same without the shifts.
inline Eigen::VectorXd reflected(const GaitProblem& p, const Eigen::VectorXd& q, bool shift) {
  const Model& model = *p.model;
  const int na = model.n_actuated;
  Eigen::VectorXd out = q;
  for (int i = 0; i < na; ++i) out(i) = p.reflection_sign[i] * q(p.mirror[i]);
  for (const char* name : {"base_yaw", "base_roll"}) {
    const int k = model.coordinateIndex(name);
    if (k >= 0) out(k) = -q(k);
  }
  if (shift) out(model.requireCoordinateIndex("base_x")) -= p.stride;
  if (const int y = model.coordinateIndex("base_y"); y >= 0)
    out(y) = shift ? -(q(y) - p.lateral_offset) : -q(y);
  return out;
}

// Take-off continuity (the last support sample equals the first flight sample), the landing
// foot at (S, L, 0) at t = T, the impact map there, and periodicity after the reflection.
inline void checkBoundaryConditions(const GaitProblem& p, const GaitSolution& solution,
                                    const StepResult& r) {
  const Model& model = *p.model;
  const int nq = model.nq;
  Workspace ws(model);
  const int ks = lastSupport(r);
  const StepSample& takeoff_support = r.samples[ks];
  const StepSample& takeoff_flight = r.samples[ks + 1];
  Eigen::VectorXd gap(2 * nq);
  gap << takeoff_support.q - takeoff_flight.q, takeoff_support.qd - takeoff_flight.qd;
  // The take-off residual c of eq. 20 itself, held to the restoration's target of 1e-6. The
  // restoration's own |c| (8e-8, integrated at 1e-10) is not the bound: the unstable dynamics
  // (docs/results.md, "What an independent solve found", 5) amplify its integration error, and
  // the sampler's integration at 1e-11, 1e-12 and 1e-13 gives |c| = 4.2e-7, 6.1e-7 and 6.2e-7.
  EXPECT_LT(gap.norm(), 1e-6);

  // The last flight sample is the landing state of z0' (eq. 22-24): the pre-landing velocity
  // as given, the landing foot at (S, L, 0).
  const StepSample& landing = r.samples.back();
  EXPECT_TRUE(landing.qd == solution.z0p.segment(p.ns, nq));
  forwardKinematics(model, ws, landing.q);
  const Eigen::Vector3d foot = contactPosition(model, ws.tree, p.landing);
  EXPECT_NEAR(foot.x(), p.stride, 1e-9);
  EXPECT_NEAR(foot.y(), p.lateral_offset, 1e-9);
  EXPECT_NEAR(foot.z(), 0.0, 1e-9);

  // The impact: post_qd the impact map of pre_qd at the landing configuration; the landing
  // foot at rest after it; momentum changed by the impulse, H (post - pre) = Jc^T impulse;
  // the energy loss KE(pre) - KE(post) (1e-9 of KE(pre)).
  const StepImpact& impact = r.impact;
  EXPECT_TRUE(impact.pre_qd == landing.qd);
  ImpactMap map(model);
  ASSERT_TRUE(impactMap(model, ws, p.landing, landing.q, impact.pre_qd, map));
  EXPECT_LT((map.xd_post - impact.post_qd).norm(), 1e-12 * impact.pre_qd.norm());
  EXPECT_LT((map.impulse - impact.impulse).norm(), 1e-12 * (1.0 + impact.impulse.norm()));
  forwardKinematics(model, ws, landing.q, impact.post_qd);
  EXPECT_LT(contactVelocity(model, ws.tree, p.landing).norm(), 1e-9);
  const Eigen::MatrixXd H = crba(model, ws, landing.q);
  forwardKinematics(model, ws, landing.q);
  const Eigen::VectorXd jump = H * (impact.post_qd - impact.pre_qd) -
                               contactJacobian(model, ws, p.landing).transpose() * impact.impulse;
  EXPECT_LT(jump.norm(), 1e-9 * (H * impact.pre_qd).norm());
  const double ke_pre = kineticEnergy(model, ws, landing.q, impact.pre_qd);
  const double ke_post = kineticEnergy(model, ws, landing.q, impact.post_qd);
  EXPECT_GE(impact.energy_loss_J, 0.0);
  EXPECT_NEAR(impact.energy_loss_J, ke_pre - ke_post, 1e-9 * ke_pre);
  EXPECT_EQ(r.metrics.impact_loss_J, impact.energy_loss_J);

  // Periodicity: Reflect of the landing configuration and of the post-impact velocity are the
  // state at t = 0 (the landing state is built from it, so up to round-off).
  EXPECT_LT((reflected(p, landing.q, true) - r.samples.front().q).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((reflected(p, impact.post_qd, false) - r.samples.front().qd).cwiseAbs().maxCoeff(),
            1e-9);
}

// Energy: E = the integral of the sampled total power (trapezoid, within 1e-3 of the step's
// integral of |power|, docs/results.md, "What an independent solve found", 6) and E = the impact
// loss (within 1e-3 of the pre-impact kinetic energy, the scale of that balance). Measured on this
// step: E 15.484 J, |work| 287 J, KE 55.4 J; the trapezoid is off by 0.027 J, the impact loss by
// 2e-6 J. The metrics are recomputed from the samples (peaks exactly, means and |work| as
// trapezoids, left/right averages exactly).
inline void checkEnergyAndMetrics(const GaitProblem& p, const StepResult& r) {
  const Model& model = *p.model;
  const int na = model.n_actuated;
  const StepMetrics& m = r.metrics;
  Workspace ws(model);
  const double abs_work = trapezoid(r, [](const StepSample& s) { return s.power.lpNorm<1>(); });
  EXPECT_NEAR(m.abs_work_J, abs_work, 1e-12 * abs_work);
  const double sampled_energy = trapezoid(r, [](const StepSample& s) { return s.power.sum(); });
  EXPECT_NEAR(m.energy_J, sampled_energy, 1e-3 * m.abs_work_J)
      << "E " << m.energy_J << " J, |work| " << m.abs_work_J << " J";
  const double ke_pre = kineticEnergy(model, ws, r.samples.back().q, r.impact.pre_qd);
  EXPECT_NEAR(m.energy_J, r.impact.energy_loss_J, 1e-3 * ke_pre)
      << "E " << m.energy_J << " J, impact loss " << r.impact.energy_loss_J << " J, KE " << ke_pre
      << " J";
  EXPECT_DOUBLE_EQ(m.mean_power_W, m.energy_J / p.period);
  EXPECT_DOUBLE_EQ(m.cost_of_transport, m.energy_J / (model.total_mass * 9.81 * p.stride));

  ASSERT_EQ(static_cast<int>(m.joints.size()), na);
  double joint_work_sum = 0.0;
  for (int j = 0; j < na; ++j) {
    const JointMetrics& jm = m.joints[j];
    EXPECT_EQ(jm.joint, model.coordinate_names[j]);
    double peak_qd = 0.0, peak_tau = 0.0, peak_pos = 0.0, peak_neg = 0.0;
    for (const StepSample& s : r.samples) {
      peak_qd = std::max(peak_qd, std::abs(s.qd(j)));
      peak_tau = std::max(peak_tau, std::abs(s.tau(j)));
      peak_pos = std::max(peak_pos, s.power(j));
      peak_neg = std::min(peak_neg, s.power(j));
    }
    EXPECT_EQ(jm.peak_velocity, peak_qd) << jm.joint;
    EXPECT_EQ(jm.peak_torque, peak_tau) << jm.joint;
    EXPECT_EQ(jm.peak_power_positive, peak_pos) << jm.joint;
    EXPECT_EQ(jm.peak_power_negative, peak_neg) << jm.joint;
    const double work = trapezoid(r, [j](const StepSample& s) { return s.power(j); });
    EXPECT_NEAR(jm.mean_power * p.period, work, 1e-3 * m.abs_work_J) << jm.joint;
    joint_work_sum += jm.mean_power * p.period;
  }
  // The joints' quadratures add up to the net-work quadrature (both under CVODES's control).
  EXPECT_NEAR(joint_work_sum, m.energy_J, 1e-9 * m.abs_work_J);

  // Left/right: entry j is joint j averaged with its mirror, named "joint/mirror".
  ASSERT_EQ(static_cast<int>(m.left_right_mean.size()), na);
  for (int j = 0; j < na; ++j) {
    const JointMetrics& lr = m.left_right_mean[j];
    const JointMetrics& ja = m.joints[j];
    const JointMetrics& jb = m.joints[p.mirror[j]];
    EXPECT_EQ(lr.joint, p.mirror[j] == j ? ja.joint : ja.joint + "/" + jb.joint);
    EXPECT_DOUBLE_EQ(lr.peak_velocity, 0.5 * (ja.peak_velocity + jb.peak_velocity));
    EXPECT_DOUBLE_EQ(lr.peak_torque, 0.5 * (ja.peak_torque + jb.peak_torque));
    EXPECT_DOUBLE_EQ(lr.peak_power_positive,
                     0.5 * (ja.peak_power_positive + jb.peak_power_positive));
    EXPECT_DOUBLE_EQ(lr.peak_power_negative,
                     0.5 * (ja.peak_power_negative + jb.peak_power_negative));
    EXPECT_DOUBLE_EQ(lr.mean_power, 0.5 * (ja.mean_power + jb.mean_power));
  }
  if (model.coordinate_names[0] == "left_hip") {
    EXPECT_EQ(m.left_right_mean[0].joint, "left_hip/right_hip");
    EXPECT_EQ(m.left_right_mean[2].joint, "right_hip/left_hip");
  }
}

// The work-energy balance of each phase: the change of the mechanical energy (kinetic plus
// potential) from its first to its last sample equals the joints' work over it (the stance
// foot, at rest, does none), the work a trapezoid of the sampled power; within 1e-3 of the
// step's integral of |power| (the trapezoid's error, as for the total).
inline void checkWorkEnergyPerPhase(const GaitProblem& p, const StepResult& r) {
  const Model& model = *p.model;
  Workspace ws(model);
  const int ks = lastSupport(r);
  const int n = static_cast<int>(r.samples.size());
  auto energy = [&](const StepSample& s) {
    return kineticEnergy(model, ws, s.q, s.qd) + potentialEnergy(model, ws, s.q);
  };
  for (const auto& [first, last] : {std::pair{0, ks}, std::pair{ks + 1, n - 1}}) {
    double work = 0.0;
    for (int k = first; k + 1 <= last; ++k) {
      const StepSample& a = r.samples[k];
      const StepSample& b = r.samples[k + 1];
      work += 0.5 * (b.t - a.t) * (a.power.sum() + b.power.sum());
    }
    const double change = energy(r.samples[last]) - energy(r.samples[first]);
    std::printf("%s: mechanical energy change %.6f J, joint work %.6f J\n",
                first == 0 ? "support" : "flight", change, work);
    EXPECT_NEAR(change, work, 1e-3 * r.metrics.abs_work_J) << (first == 0 ? "support" : "flight");
  }
}

// The validity report recomputed from the samples: normal force, friction ratio (the circular
// cone on a free base), foot heights and every URDF limit the model gives (effort, velocity,
// position).
inline void checkValidityReport(const GaitProblem& p, const StepResult& r, double mu) {
  const Model& model = *p.model;
  const int na = model.n_actuated;
  const int nc = model.contact_dim();
  const int rz = nc - 1;  // the ground force's z row: (x, z) planar, (x, y, z) free
  Workspace ws(model);
  double min_fz = std::numeric_limits<double>::infinity(), t_fz = 0.0;
  double max_ratio = 0.0;
  double min_swing = std::numeric_limits<double>::infinity();
  double min_flight = std::numeric_limits<double>::infinity(), t_flight = 0.0;
  for (const StepSample& s : r.samples) {
    forwardKinematics(model, ws, s.q);
    const double h_stance = contactPosition(model, ws.tree, p.stance).z();
    const double h_landing = contactPosition(model, ws.tree, p.landing).z();
    if (s.phase == StepPhase::kSupport) {
      if (s.grf(rz) < min_fz) {
        min_fz = s.grf(rz);
        t_fz = s.t;
      }
      if (s.grf(rz) > 0.0) max_ratio = std::max(max_ratio, s.grf.head(rz).norm() / s.grf(rz));
      min_swing = std::min(min_swing, h_landing);
    } else if (std::min(h_stance, h_landing) < min_flight) {
      min_flight = std::min(h_stance, h_landing);
      t_flight = s.t;
    }
  }
  const StepValidity& v = r.validity;
  std::size_t limits = 0;
  for (int j = 0; j < na; ++j) {
    const JointLimits& l = model.bodies[model.body_of_coordinate[j]].limits;
    limits +=
        (l.effort > 0.0) + (l.velocity > 0.0) + 2 * (l.has_position_limits && l.upper > l.lower);
  }
  ASSERT_EQ(v.checks.size(), 4u + limits);
  const ValidityCheck* normal = findCheck(v, "min_normal_force_N");
  ASSERT_NE(normal, nullptr);
  EXPECT_EQ(normal->worst, min_fz);
  EXPECT_EQ(normal->t, t_fz);
  EXPECT_EQ(normal->limit, 0.0);
  EXPECT_EQ(normal->ok, min_fz >= 0.0);
  const ValidityCheck* friction = findCheck(v, "max_friction_ratio");
  ASSERT_NE(friction, nullptr);
  EXPECT_DOUBLE_EQ(friction->worst, max_ratio);
  EXPECT_EQ(friction->limit, mu);
  EXPECT_EQ(friction->ok, max_ratio <= mu);
  const ValidityCheck* swing = findCheck(v, "min_swing_foot_height_m");
  ASSERT_NE(swing, nullptr);
  EXPECT_EQ(swing->worst, min_swing);
  EXPECT_EQ(swing->detail, model.contacts[p.landing].name);
  EXPECT_EQ(swing->ok, min_swing >= -1e-9);
  const ValidityCheck* flight = findCheck(v, "min_foot_height_flight_m");
  ASSERT_NE(flight, nullptr);
  EXPECT_EQ(flight->worst, min_flight);
  EXPECT_EQ(flight->t, t_flight);
  // The landing foot touches down at height 0 at t = T, so the minimum is at most ~0.
  EXPECT_LT(flight->worst, 1e-9);
  EXPECT_LE(flight->limit, -1e-9);
  EXPECT_GT(flight->limit, -1e-5);  // the take-off gap is of the continuity residual's size
  EXPECT_EQ(flight->ok, min_flight >= flight->limit);
  for (int j = 0; j < na; ++j) {
    const std::string& name = model.coordinate_names[j];
    const JointLimits& l = model.bodies[model.body_of_coordinate[j]].limits;
    if (l.effort > 0.0) {
      const ValidityCheck* torque = findCheck(v, "max_abs_joint_torque", name);
      ASSERT_NE(torque, nullptr) << name;
      EXPECT_EQ(torque->worst, r.metrics.joints[j].peak_torque);
      EXPECT_EQ(torque->limit, l.effort);
      EXPECT_EQ(torque->ok, torque->worst <= l.effort);
    }
    if (l.velocity > 0.0) {
      const ValidityCheck* velocity = findCheck(v, "max_abs_joint_velocity", name);
      ASSERT_NE(velocity, nullptr) << name;
      EXPECT_EQ(velocity->worst, r.metrics.joints[j].peak_velocity);
      EXPECT_EQ(velocity->limit, l.velocity);
      EXPECT_EQ(velocity->ok, velocity->worst <= l.velocity);
    }
    if (l.has_position_limits && l.upper > l.lower) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const StepSample& s : r.samples) lo = std::min(lo, s.q(j)), hi = std::max(hi, s.q(j));
      const ValidityCheck* low = findCheck(v, "min_joint_position", name);
      const ValidityCheck* high = findCheck(v, "max_joint_position", name);
      ASSERT_NE(low, nullptr) << name;
      ASSERT_NE(high, nullptr) << name;
      EXPECT_EQ(low->worst, lo);
      EXPECT_EQ(high->worst, hi);
      EXPECT_EQ(low->limit, l.lower);
      EXPECT_EQ(high->limit, l.upper);
      EXPECT_EQ(low->ok, lo >= l.lower);
      EXPECT_EQ(high->ok, hi <= l.upper);
    }
  }
}

}  // namespace gaitopt::testing
