#include "core/result/step_validity.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/workspace.hpp"

namespace gaitopt {
namespace {

constexpr double kHeightTolerance = 1e-9;  // [m]: round-off of a foot placed at height 0

// The extreme (smallest or largest) of a quantity over the samples, with where it occurred.
class Extreme {
 public:
  explicit Extreme(bool minimum) : minimum_(minimum) {}
  void add(double value, double t, const std::string& detail) {
    if (seen_ && (minimum_ ? value >= worst_ : value <= worst_)) return;
    seen_ = true;
    worst_ = value;
    t_ = t;
    detail_ = detail;
  }
  // The check against `limit`; a quantity never seen reports 0 at t = 0 and holds.
  ValidityCheck check(std::string name, double limit) const {
    ValidityCheck c;
    c.name = std::move(name);
    c.worst = worst_;
    c.t = t_;
    c.limit = limit;
    c.ok = !seen_ || (minimum_ ? worst_ >= limit : worst_ <= limit);
    c.detail = detail_;
    return c;
  }

 private:
  bool minimum_;
  bool seen_ = false;
  double worst_ = 0.0;
  double t_ = 0.0;
  std::string detail_;
};

}  // namespace

StepValidity checkValidity(const GaitProblem& problem, const StepResult& result,
                           double friction_coefficient) {
  const Model& model = *problem.model;
  const int na = model.n_actuated;
  Workspace ws(model);
  const std::string& stance_name = model.contacts[problem.stance].name;
  const std::string& landing_name = model.contacts[problem.landing].name;
  int normal_row = 0;
  for (int r = 0; r < model.contact_dim(); ++r)
    if (model.contactAxis(r) == 2) normal_row = r;

  Extreme normal(true), friction(false), swing(true), flight(true);
  int no_ratio = 0;  // support samples with fz <= 0
  bool first_flight = true;
  double takeoff_gap = 0.0;  // [m] stance foot height in the first flight sample
  for (const StepSample& s : result.samples) {
    forwardKinematics(model, ws, s.q);
    if (s.phase == StepPhase::kSupport) {
      const double fz = s.grf(normal_row);
      normal.add(fz, s.t, stance_name);
      if (fz > 0.0) {
        double tangential2 = 0.0;
        for (int r = 0; r < model.contact_dim(); ++r)
          if (r != normal_row) tangential2 += s.grf(r) * s.grf(r);
        friction.add(std::sqrt(tangential2) / fz, s.t, stance_name);
      } else {
        ++no_ratio;
      }
      swing.add(contactPosition(model, ws.tree, problem.landing).z(), s.t, landing_name);
    } else {
      const double stance_height = contactPosition(model, ws.tree, problem.stance).z();
      if (first_flight) takeoff_gap = std::abs(stance_height);
      first_flight = false;
      flight.add(stance_height, s.t, stance_name);
      flight.add(contactPosition(model, ws.tree, problem.landing).z(), s.t, landing_name);
    }
  }

  StepValidity validity;
  validity.checks.push_back(normal.check("min_normal_force_N", 0.0));
  ValidityCheck ratio = friction.check("max_friction_ratio", friction_coefficient);
  if (no_ratio > 0) {
    ratio.detail = stance_name + "; " + std::to_string(no_ratio) +
                   " samples with fz <= 0 left out (see min_normal_force_N)";
  }
  validity.checks.push_back(std::move(ratio));
  validity.checks.push_back(swing.check("min_swing_foot_height_m", -kHeightTolerance));
  validity.checks.push_back(
      flight.check("min_foot_height_flight_m", -(kHeightTolerance + takeoff_gap)));

  // Joint limits, only where the URDF gives one (0 = not given).
  for (int pass = 0; pass < 2; ++pass) {
    const bool torque = pass == 0;
    for (int j = 0; j < na; ++j) {
      const JointLimits& limits = model.bodies[model.body_of_coordinate[j]].limits;
      const double limit = torque ? limits.effort : limits.velocity;
      if (!(limit > 0.0)) continue;
      Extreme peak(false);
      for (const StepSample& s : result.samples)
        peak.add(std::abs(torque ? s.tau(j) : s.qd(j)), s.t, model.coordinate_names[j]);
      validity.checks.push_back(
          peak.check(torque ? "max_abs_joint_torque" : "max_abs_joint_velocity", limit));
    }
  }
  // Position limits, both sides, where the URDF gives them.
  for (int j = 0; j < na; ++j) {
    const JointLimits& limits = model.bodies[model.body_of_coordinate[j]].limits;
    if (!limits.has_position_limits || !(limits.upper > limits.lower)) continue;
    Extreme low(true), high(false);
    for (const StepSample& s : result.samples) {
      low.add(s.q(j), s.t, model.coordinate_names[j]);
      high.add(s.q(j), s.t, model.coordinate_names[j]);
    }
    validity.checks.push_back(low.check("min_joint_position", limits.lower));
    validity.checks.push_back(high.check("max_joint_position", limits.upper));
  }
  return validity;
}

}  // namespace gaitopt
