#include "api/dds/trajectory_samples.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace gaitopt::api {
namespace {

using nlohmann::json;

std::vector<double> doubles(const json& v) { return v.get<std::vector<double>>(); }

json parseResult(const std::string& text) {
  json r = json::parse(text, nullptr, false);
  if (!r.is_object() || !r.contains("trajectory") || !r.contains("model"))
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
    const json& model = r.at("model");
    g.model_name(model.at("name").get<std::string>());
    g.coordinate_names(model.at("coordinates").get<std::vector<std::string>>());
    g.actuated_joint_names(model.at("actuated").get<std::vector<std::string>>());
    const json& gait = r.at("gait");
    g.stance(gait.at("stance").get<std::string>());
    g.stride(gait.at("stride").get<double>());
    g.period(gait.at("period").get<double>());
    g.support_ratio(gait.at("support_ratio").get<double>());
    // The result lists each pair in both directions; the sample carries each pair once.
    for (const json& pair : model.at("mirror")) {
      const std::string a = pair.at(0), b = pair.at(1);
      bool seen = false;
      for (const auto& m : g.mirror()) seen = seen || (m.left() == b && m.right() == a);
      if (seen) continue;
      gaitopt::MirrorPair p;
      p.left(a);
      p.right(b);
      g.mirror().push_back(p);
    }
    const json& tr = r.at("trajectory");
    const std::size_t n = tr.at("t").size();
    g.samples().resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      gaitopt::TrajectorySample& s = g.samples()[i];
      s.t(tr.at("t").at(i).get<double>());
      s.phase(tr.at("phase").at(i) == "flight" ? gaitopt::FLIGHT : gaitopt::SUPPORT);
      s.q(doubles(tr.at("q").at(i)));
      s.qd(doubles(tr.at("qd").at(i)));
      s.qdd(doubles(tr.at("qdd").at(i)));
      s.tau(doubles(tr.at("tau").at(i)));
      s.power(doubles(tr.at("power").at(i)));
      if (!tr.at("grf").at(i).is_null()) s.grf(doubles(tr.at("grf").at(i)));
    }
    const json& impact = r.at("impact");
    g.impact().pre_qd(doubles(impact.at("pre_qd")));
    g.impact().post_qd(doubles(impact.at("post_qd")));
    g.impact().impulse(doubles(impact.at("impulse")));
    g.impact().energy_loss_J(impact.at("energy_loss_J").get<double>());
    const json& m = r.at("metrics");
    g.metrics().energy_J(m.at("energy_J").get<double>());
    g.metrics().mean_power_W(m.at("mean_power_W").get<double>());
    g.metrics().cost_of_transport(m.at("cost_of_transport").get<double>());
    g.metrics().impact_loss_J(m.at("impact_loss_J").get<double>());
    g.metrics().abs_work_J(m.at("abs_work_J").get<double>());
    for (const json& j : m.at("joints")) {
      gaitopt::JointSummary jm;
      jm.joint(j.at("joint").get<std::string>());
      jm.peak_velocity(j.at("peak_velocity").get<double>());
      jm.peak_torque(j.at("peak_torque").get<double>());
      jm.peak_power_positive(j.at("peak_power_positive").get<double>());
      jm.peak_power_negative(j.at("peak_power_negative").get<double>());
      jm.mean_power(j.at("mean_power").get<double>());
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
    jt.header().frame_id(r.at("model").at("base_link").get<std::string>());
    const auto actuated = r.at("model").at("actuated").get<std::vector<std::string>>();
    jt.joint_names(actuated);
    const std::size_t na = actuated.size();
    const json& tr = r.at("trajectory");
    const std::size_t n = tr.at("t").size();
    auto head = [na](const json& v) {
      std::vector<double> all = v.get<std::vector<double>>();
      all.resize(na);  // the actuated joints come first in q
      return all;
    };
    for (std::size_t i = 0; i < n; ++i) {
      const double t = tr.at("t").at(i).get<double>();
      if (i + 1 < n && tr.at("t").at(i + 1).get<double>() == t) continue;  // take-off, once
      trajectory_msgs::msg::dds_::JointTrajectoryPoint_ p;
      p.positions(head(tr.at("q").at(i)));
      p.velocities(head(tr.at("qd").at(i)));
      p.accelerations(head(tr.at("qdd").at(i)));
      p.effort(tr.at("tau").at(i).get<std::vector<double>>());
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
