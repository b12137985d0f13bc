#include "api/result_json.hpp"

#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "api/result_keys.hpp"

namespace gaitopt::api {
namespace {

using Json = nlohmann::ordered_json;
using namespace result_keys;

std::string key(const std::string& path, const char* k) { return path + "." + k; }
std::string at(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

// A finite number, or an error naming where (the path is built only on failure).
Json number(double v, const std::function<std::string()>& path) {
  if (!std::isfinite(v)) {
    const std::string p = path();
    std::ostringstream value;
    value << v;
    throw ApiError("non_finite_result", p, p + ": not finite (" + value.str() + ")");
  }
  return v;
}
Json number(double v, const std::string& path) {
  return number(v, [&] { return path; });
}

Json vector(const Eigen::VectorXd& v, const std::string& path, Eigen::Index size) {
  if (v.size() != size) {
    throw ApiError(
        "invalid_result", path,
        path + ": has " + std::to_string(v.size()) + " entries, expected " + std::to_string(size));
  }
  Json out = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i)
    out.push_back(number(v(i), [&] { return at(path, static_cast<std::size_t>(i)); }));
  return out;
}

Json vector(const std::vector<double>& v, const std::string& path) {
  Json out = Json::array();
  for (std::size_t i = 0; i < v.size(); ++i)
    out.push_back(number(v[i], [&] { return at(path, i); }));
  return out;
}

Json point(const Eigen::Vector3d& p, const std::string& path) {
  return vector(Eigen::VectorXd(p), path, 3);
}

Json modelJson(const GaitJob& job) {
  const Model& m = *job.model.model;
  Json out;
  out[kName] = m.name;
  out[kUrdf] = job.model.urdf;
  out[kBase] = baseName(m.base);
  out[kBaseLink] = m.base_link;
  out[kCoordinates] = m.coordinate_names;
  out[kActuated] = std::vector<std::string>(m.coordinate_names.begin(),
                                            m.coordinate_names.begin() + m.n_actuated);
  Json contacts;
  contacts["left"] = {{kLink, job.model.left.link},
                      {kPoint, point(job.model.left.point_L, "model.contacts.left.point")}};
  contacts["right"] = {{kLink, job.model.right.link},
                       {kPoint, point(job.model.right.point_L, "model.contacts.right.point")}};
  out[kContacts] = contacts;
  Json mirror = Json::array();
  for (const auto& [l, r] : job.model.mirror) mirror.push_back(Json::array({l, r}));
  for (const auto& [l, r] : job.model.mirror) mirror.push_back(Json::array({r, l}));
  out[kMirror] = mirror;
  // A planar result keeps its format: the list appears there only when some joint is negated.
  if (m.base == FloatingBase::kFree || !job.model.mirror_negate.empty())
    out[kMirrorNegate] = job.model.mirror_negate;
  out[kGravity] = point(m.gravity_W, "model.gravity");
  return out;
}

Json jointMetricsJson(const std::vector<JointMetrics>& joints, const std::string& path,
                      const Model& model) {
  if (static_cast<int>(joints.size()) != model.n_actuated) {
    throw ApiError("invalid_result", path,
                   path + ": has " + std::to_string(joints.size()) + " joints, expected " +
                       std::to_string(model.n_actuated));
  }
  Json out = Json::array();
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const JointMetrics& j = joints[i];
    const std::string p = at(path, i);
    Json o;
    o[kJoint] = j.joint;
    o[kPeakVelocity] = number(j.peak_velocity, key(p, kPeakVelocity));
    o[kPeakTorque] = number(j.peak_torque, key(p, kPeakTorque));
    o[kPeakPowerPositive] = number(j.peak_power_positive, key(p, kPeakPowerPositive));
    o[kPeakPowerNegative] = number(j.peak_power_negative, key(p, kPeakPowerNegative));
    o[kMeanPower] = number(j.mean_power, key(p, kMeanPower));
    out.push_back(o);
  }
  return out;
}

Json trajectoryJson(const StepResult& step, const Model& model) {
  const Eigen::Index nq = model.nq, na = model.n_actuated, nc = model.contact_dim();
  Json t = Json::array(), phase = Json::array(), q = Json::array(), qd = Json::array(),
       qdd = Json::array(), tau = Json::array(), power = Json::array(), grf = Json::array();
  for (std::size_t k = 0; k < step.samples.size(); ++k) {
    const StepSample& s = step.samples[k];
    t.push_back(number(s.t, at("trajectory.t", k)));
    const bool support = s.phase == StepPhase::kSupport;
    phase.push_back(support ? kSupport : kFlight);
    q.push_back(vector(s.q, at("trajectory.q", k), nq));
    qd.push_back(vector(s.qd, at("trajectory.qd", k), nq));
    qdd.push_back(vector(s.qdd, at("trajectory.qdd", k), nq));
    tau.push_back(vector(s.tau, at("trajectory.tau", k), na));
    power.push_back(vector(s.power, at("trajectory.power", k), na));
    if (support) {
      grf.push_back(vector(s.grf, at("trajectory.grf", k), nc));
    } else {
      grf.push_back(nullptr);
    }
  }
  Json out;
  out[kT] = t;
  out[kPhase] = phase;
  out[kQ] = q;
  out[kQd] = qd;
  out[kQdd] = qdd;
  out[kTau] = tau;
  out[kPower] = power;
  out[kGrf] = grf;
  return out;
}

Json settingsJson(const GaitJob& job) {
  const GaitSolverOptions& o = job.solver;
  Json cost;
  cost["type"] = costTypeName(o.cost.type);
  if (o.cost.type == CostType::kPositiveWork)
    cost["smoothing_W"] = number(o.cost.smoothing_W, "job.cost.smoothing_W");
  Json solver;
  solver["nodes"] = o.nodes;
  solver["minimizer"] = minimizerName(o.minimizer);
  solver["torque_weight"] = number(o.torque_weight, "job.solver.torque_weight");
  solver["control_scale"] = number(o.control_scale, "job.solver.control_scale");
  solver["continuity_tolerance"] =
      number(o.continuity_tolerance, "job.solver.continuity_tolerance");
  solver["gradient_tolerance"] = number(o.gradient_tolerance, "job.solver.gradient_tolerance");
  solver["function_tolerance"] = number(o.function_tolerance, "job.solver.function_tolerance");
  solver["max_iterations"] = o.max_iterations;
  solver["max_time_seconds"] = number(o.max_time_seconds, "job.solver.max_time_seconds");
  solver["max_corrections"] = o.max_corrections;
  solver["integration_tolerance"] =
      number(o.integration_tolerance, "job.solver.integration_tolerance");
  solver["cost_tolerance"] = number(o.cost_tolerance, "job.solver.cost_tolerance");
  solver["adjoint_tolerance"] = number(o.adjoint_tolerance, "job.solver.adjoint_tolerance");
  solver["threads"] = job.threads;
  const RestorationOptions& r = o.restoration;
  solver["restoration"] = {
      {"max_iterations", r.max_iterations},
      {"tolerance", number(r.tolerance, "job.solver.restoration.tolerance")},
      {"initial_damping", number(r.initial_damping, "job.solver.restoration.initial_damping")},
      {"max_time_seconds", number(r.max_time_seconds, "job.solver.restoration.max_time_seconds")},
      {"velocity_row_scale_s",
       number(r.velocity_row_scale_s, "job.solver.restoration.velocity_row_scale_s")}};
  const PhysicalConstraints& p = job.solver.physical;
  Json constraints;
  constraints["normal_force"] = p.normal_force;
  constraints["friction"] = p.friction;
  constraints["foot_clearance"] = p.foot_clearance;
  constraints["torque_limits"] = p.torque_limits;
  constraints["velocity_limits"] = p.velocity_limits;
  constraints["friction_coefficient"] =
      number(p.friction_coefficient, "job.constraints.friction_coefficient");
  constraints["weight"] = number(p.weight, "job.constraints.weight");
  constraints["margin"] = number(p.margin, "job.constraints.margin");
  Json out;
  out["cost"] = cost;
  out["solver"] = solver;
  out["constraints"] = constraints;
  out["samples"] = job.sampler.samples;
  return out;
}

Json convergenceJson(const GaitSolverSummary& s) {
  const std::string p = "convergence";
  Json out;
  out["termination"] = toString(s.termination);
  out["converged"] = s.converged();
  out["message"] = s.message;
  out["minimizer"] = minimizerName(s.minimizer);
  out["nodes"] = s.nodes;
  out["iterations"] = s.iterations;
  out["restoration_iterations"] = s.restoration_iterations;
  out["evaluations"] = {{"function", s.function_evaluations},
                        {"gradient", s.gradient_evaluations},
                        {"residual", s.residual_evaluations},
                        {"jacobian", s.jacobian_evaluations}};
  out["energy_J"] = number(s.final_energy, key(p, "energy_J"));
  out["objective"] = number(s.final_objective, key(p, "objective"));
  out["initial_residual"] = number(s.initial_residual, key(p, "initial_residual"));
  out["residual"] = number(s.final_residual, key(p, "residual"));
  out["initial_gradient_norm"] = number(s.initial_gradient_norm, key(p, "initial_gradient_norm"));
  out["gradient_norm"] = number(s.final_gradient_norm, key(p, "gradient_norm"));
  out["support_ratio"] = number(s.support_ratio, key(p, "support_ratio"));
  out["histories"] = {
      {"energy_J", vector(s.energy_history, "convergence.histories.energy_J")},
      {"gradient_norm", vector(s.gradient_norm_history, "convergence.histories.gradient_norm")},
      {"residual", vector(s.residual_history, "convergence.histories.residual")}};
  const std::string tp = "convergence.times";
  out["times"] = {
      {"forward_seconds", number(s.forward_seconds, key(tp, "forward_seconds"))},
      {"adjoint_seconds", number(s.adjoint_seconds, key(tp, "adjoint_seconds"))},
      {"jacobian_seconds", number(s.jacobian_seconds, key(tp, "jacobian_seconds"))},
      {"line_search_seconds", number(s.line_search_seconds, key(tp, "line_search_seconds"))},
      {"restoration_seconds", number(s.restoration_seconds, key(tp, "restoration_seconds"))},
      {"total_seconds", number(s.total_seconds, key(tp, "total_seconds"))}};
  return out;
}

Json solutionJson(const GaitProblem& problem, const GaitSolution& solution) {
  Json out;
  out[kNodes] = static_cast<int>(solution.V.rows());
  out[kZ0p] = vector(solution.z0p, "solution.z0p", problem.nz0());
  if (solution.V.cols() != problem.nv()) {
    throw ApiError("invalid_result", "solution.V",
                   "solution.V: has " + std::to_string(solution.V.cols()) + " columns, expected " +
                       std::to_string(problem.nv()));
  }
  Json V = Json::array();
  for (Eigen::Index i = 0; i < solution.V.rows(); ++i)
    V.push_back(vector(Eigen::VectorXd(solution.V.row(i).transpose()),
                       at("solution.V", static_cast<std::size_t>(i)), problem.nv()));
  out[kControls] = V;
  return out;
}

bool isScalar(const Json& v) { return !v.is_object() && !v.is_array(); }
bool isFlatArray(const Json& v) {
  return v.is_array() && std::all_of(v.begin(), v.end(), [](const Json& e) { return isScalar(e); });
}

// Names come from the user's URDF, whose XML entities can encode bytes that are not UTF-8:
// they are written as U+FFFD rather than failing the result.
std::string text(const Json& v) { return v.dump(-1, ' ', false, Json::error_handler_t::replace); }

// Objects indented, flat arrays on one line, arrays of flat arrays one inner array per line.
void dump(const Json& v, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent) + 2, ' ');
  if (v.is_object() && !v.empty()) {
    out += "{\n";
    std::size_t i = 0;
    for (auto it = v.begin(); it != v.end(); ++it, ++i) {
      out += pad + text(Json(it.key())) + ": ";
      dump(it.value(), indent + 2, out);
      out += i + 1 < v.size() ? ",\n" : "\n";
    }
    out += std::string(static_cast<std::size_t>(indent), ' ') + "}";
  } else if (v.is_array() && !v.empty() && !isFlatArray(v)) {
    out += "[\n";
    for (std::size_t i = 0; i < v.size(); ++i) {
      out += pad;
      if (isFlatArray(v[i])) {
        out += text(v[i]);
      } else {
        dump(v[i], indent + 2, out);
      }
      out += i + 1 < v.size() ? ",\n" : "\n";
    }
    out += std::string(static_cast<std::size_t>(indent), ' ') + "]";
  } else {
    out += text(v);
  }
}

}  // namespace

std::string writeResultJson(const GaitJob& job, const StepResult& step,
                            const GaitSolverSummary& summary, const GaitSolution& solution) {
  const GaitProblem& problem = job.problem;
  const Model& model = *problem.model;
  Json doc;
  doc[kModel] = modelJson(job);
  Json gait = {{kStride, number(step.stride, "gait.stride")},
               {kPeriod, number(step.period, "gait.period")},
               {kSupportRatio, number(step.support_ratio, "gait.support_ratio")},
               {kSupportRatioHeld, job.solver.fixed_support_ratio.has_value()},
               {kStance, job.stance}};
  if (model.base == FloatingBase::kFree)
    gait[kLateralOffset] = number(problem.lateral_offset, "gait.lateral_offset");
  doc[kGait] = gait;
  doc[kTrajectory] = trajectoryJson(step, model);

  const StepImpact& im = step.impact;
  doc[kImpact] = {{kPreQd, vector(im.pre_qd, "impact.pre_qd", model.nq)},
                  {kPostQd, vector(im.post_qd, "impact.post_qd", model.nq)},
                  {kImpulse, vector(im.impulse, "impact.impulse", model.contact_dim())},
                  {kEnergyLoss, number(im.energy_loss_J, "impact.energy_loss_J")}};

  const StepMetrics& me = step.metrics;
  Json metrics;
  metrics[kEnergy] = number(me.energy_J, "metrics.energy_J");
  metrics[kMeanPowerTotal] = number(me.mean_power_W, "metrics.mean_power_W");
  metrics[kCostOfTransport] = number(me.cost_of_transport, "metrics.cost_of_transport");
  metrics[kImpactLoss] = number(me.impact_loss_J, "metrics.impact_loss_J");
  metrics[kAbsWork] = number(me.abs_work_J, "metrics.abs_work_J");
  metrics[kJoints] = jointMetricsJson(me.joints, "metrics.joints", model);
  metrics[kLeftRightMean] = jointMetricsJson(me.left_right_mean, "metrics.left_right_mean", model);
  doc[kMetrics] = metrics;

  Json checks = Json::array();
  for (std::size_t i = 0; i < step.validity.checks.size(); ++i) {
    const ValidityCheck& c = step.validity.checks[i];
    const std::string p = at("validity.checks", i);
    checks.push_back({{"name", c.name},
                      {"worst", number(c.worst, key(p, "worst"))},
                      {"t", number(c.t, key(p, "t"))},
                      {"limit", number(c.limit, key(p, "limit"))},
                      {"ok", c.ok},
                      {"detail", c.detail}});
  }
  doc[kValidity] = {{"ok", step.validity.ok()}, {"checks", checks}};
  doc[kConvergence] = convergenceJson(summary);
  doc[kJob] = settingsJson(job);
  doc[kSolution] = solutionJson(problem, solution);

  std::string out;
  dump(doc, 0, out);
  out += "\n";
  return out;
}

}  // namespace gaitopt::api
