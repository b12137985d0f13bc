#include "api/dds/trajectory_samples.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "api/result_keys.hpp"

namespace gaitopt::api {
namespace {

using nlohmann::json;
using namespace result_keys;

std::vector<double> doubles(const json& v) { return v.get<std::vector<double>>(); }

json parseResult(const std::string& text) {
  json r = json::parse(text, nullptr, false);
  if (!r.is_object() || !r.contains(kTrajectory) || !r.contains(kModel))
    throw ApiError("invalid_result", "", "not a gaitopt result");
  return r;
}

// Seconds and nanoseconds, as builtin_interfaces Time and Duration hold them.
template <typename Stamp>
void setSeconds(Stamp& stamp, double t) {
  double sec = std::floor(t);
  long long ns = std::llround((t - sec) * 1e9);
  if (ns >= 1000000000LL) {
    sec += 1.0;
    ns -= 1000000000LL;
  }
  stamp.sec(static_cast<int32_t>(sec));
  stamp.nanosec(static_cast<uint32_t>(ns));
}

template <typename F>
auto readResult(F&& f) {
  try {
    return f();
  } catch (const json::exception& e) {
    throw ApiError("invalid_result", "", std::string("not a gaitopt result: ") + e.what());
  }
}

gaitopt::GaitTrajectory gaitTrajectory(const std::string& job_id, const std::string& result_json,
                                       const json& r) {
  return readResult([&] {
    gaitopt::GaitTrajectory g;
    g.job_id(job_id);
    const json& model = r.at(kModel);
    g.model_name(model.at(kName).get<std::string>());
    g.base(model.at(kBase).get<std::string>());
    g.coordinate_names(model.at(kCoordinates).get<std::vector<std::string>>());
    g.actuated_joint_names(model.at(kActuated).get<std::vector<std::string>>());
    const json& gait = r.at(kGait);
    g.stance(gait.at(kStance).get<std::string>());
    g.stride(gait.at(kStride).get<double>());
    g.period(gait.at(kPeriod).get<double>());
    g.support_ratio(gait.at(kSupportRatio).get<double>());
    g.lateral_offset(gait.value(kLateralOffset, 0.0));
    if (model.contains(kMirrorNegate))
      g.mirror_negate(model.at(kMirrorNegate).get<std::vector<std::string>>());
    // The result lists each pair in both directions; the sample carries each pair once.
    for (const json& pair : model.at(kMirror)) {
      const std::string a = pair.at(0), b = pair.at(1);
      bool seen = false;
      for (const auto& m : g.mirror()) seen = seen || (m.left() == b && m.right() == a);
      if (seen) continue;
      gaitopt::MirrorPair p;
      p.left(a);
      p.right(b);
      g.mirror().push_back(p);
    }
    const json& tr = r.at(kTrajectory);
    const std::size_t n = tr.at(kT).size();
    g.samples().resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      gaitopt::TrajectorySample& s = g.samples()[i];
      s.t(tr.at(kT).at(i).get<double>());
      s.phase(tr.at(kPhase).at(i) == kFlight ? gaitopt::FLIGHT : gaitopt::SUPPORT);
      s.q(doubles(tr.at(kQ).at(i)));
      s.qd(doubles(tr.at(kQd).at(i)));
      s.qdd(doubles(tr.at(kQdd).at(i)));
      s.tau(doubles(tr.at(kTau).at(i)));
      s.power(doubles(tr.at(kPower).at(i)));
      if (!tr.at(kGrf).at(i).is_null()) s.grf(doubles(tr.at(kGrf).at(i)));
    }
    const json& impact = r.at(kImpact);
    g.impact().pre_qd(doubles(impact.at(kPreQd)));
    g.impact().post_qd(doubles(impact.at(kPostQd)));
    g.impact().impulse(doubles(impact.at(kImpulse)));
    g.impact().energy_loss_J(impact.at(kEnergyLoss).get<double>());
    const json& m = r.at(kMetrics);
    g.metrics().energy_J(m.at(kEnergy).get<double>());
    g.metrics().mean_power_W(m.at(kMeanPowerTotal).get<double>());
    g.metrics().cost_of_transport(m.at(kCostOfTransport).get<double>());
    g.metrics().impact_loss_J(m.at(kImpactLoss).get<double>());
    g.metrics().abs_work_J(m.at(kAbsWork).get<double>());
    for (const json& j : m.at(kJoints)) {
      gaitopt::JointSummary jm;
      jm.joint(j.at(kJoint).get<std::string>());
      jm.peak_velocity(j.at(kPeakVelocity).get<double>());
      jm.peak_torque(j.at(kPeakTorque).get<double>());
      jm.peak_power_positive(j.at(kPeakPowerPositive).get<double>());
      jm.peak_power_negative(j.at(kPeakPowerNegative).get<double>());
      jm.mean_power(j.at(kMeanPower).get<double>());
      g.metrics().joints().push_back(jm);
    }
    g.result_json(result_json);
    return g;
  });
}

trajectory_msgs::msg::dds_::JointTrajectory_ jointTrajectory(const json& r,
                                                             double stamp_unix_seconds) {
  return readResult([&] {
    trajectory_msgs::msg::dds_::JointTrajectory_ jt;
    setSeconds(jt.header().stamp(), stamp_unix_seconds);
    jt.header().frame_id(r.at(kModel).at(kBaseLink).get<std::string>());
    const auto actuated = r.at(kModel).at(kActuated).get<std::vector<std::string>>();
    jt.joint_names(actuated);
    const std::size_t na = actuated.size();
    const json& tr = r.at(kTrajectory);
    const std::size_t n = tr.at(kT).size();
    auto head = [na](const json& v) {
      std::vector<double> all = v.get<std::vector<double>>();
      all.resize(na);  // the actuated joints come first in q
      return all;
    };
    for (std::size_t i = 0; i < n; ++i) {
      const double t = tr.at(kT).at(i).get<double>();
      if (i + 1 < n && tr.at(kT).at(i + 1).get<double>() == t) continue;  // take-off, once
      trajectory_msgs::msg::dds_::JointTrajectoryPoint_ p;
      p.positions(head(tr.at(kQ).at(i)));
      p.velocities(head(tr.at(kQd).at(i)));
      p.accelerations(head(tr.at(kQdd).at(i)));
      p.effort(tr.at(kTau).at(i).get<std::vector<double>>());
      setSeconds(p.time_from_start(), t);
      jt.points().push_back(std::move(p));
    }
    return jt;
  });
}

}  // namespace

TrajectorySamples trajectorySamples(const std::string& job_id, const std::string& result_json,
                                    double stamp_unix_seconds) {
  const json r = parseResult(result_json);
  return {gaitTrajectory(job_id, result_json, r), jointTrajectory(r, stamp_unix_seconds)};
}

}  // namespace gaitopt::api
