#include "api/step_poses.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "api/result_keys.hpp"
#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/workspace.hpp"

namespace gaitopt::api {
namespace {

using json = nlohmann::ordered_json;
namespace keys = result_keys;

[[noreturn]] void invalid(const std::string& path, const std::string& problem) {
  throw ApiError("invalid_result", path, path + ": " + problem);
}

// The base link's body: the floating base's virtual bodies (one per base coordinate, a chain
// from the world) come first, and the last of them carries the base link (core/model).
int baseBody(const Model& model) { return model.n_orientation + model.n_position - 1; }

// True when body `b` is `ancestor` or lies below it.
bool isOnChain(const Model& model, int b, int ancestor) {
  for (; b >= 0; b = model.bodies[b].parent)
    if (b == ancestor) return true;
  return false;
}

int requireContact(const Model& model, const char* name) {
  const int c = model.contactIndex(name);
  if (c < 0) invalid("model.contacts", std::string("the model has no contact ") + name);
  return c;
}

// Micrometres: far below a pixel, and a third of the text of a double's 17 digits.
json point(const Eigen::Vector3d& p) {
  json out = json::array();
  for (int i = 0; i < 3; ++i) out.push_back(std::round(p(i) * 1e6) / 1e6);
  return out;
}

const json& member(const json& object, const char* key, const std::string& path) {
  if (!object.is_object() || !object.contains(key)) invalid(path, std::string("no ") + key);
  return object.at(key);
}

}  // namespace

StepPoses computeStepPoses(const Model& model, const std::vector<Eigen::VectorXd>& q) {
  const int left = requireContact(model, "left_foot");
  const int right = requireContact(model, "right_foot");
  const int base = baseBody(model);
  const int left_body = model.contacts[left].body;
  const int right_body = model.contacts[right].body;

  StepPoses out;
  for (int b = base; b < static_cast<int>(model.bodies.size()); ++b) {
    const Body& body = model.bodies[b];
    PoseBody p;
    p.link = body.link_name;
    p.joint = body.joint_name;
    p.parent = b == base ? -1 : body.parent - base;
    // A body on both chains (the base, a pelvis) belongs to neither leg.
    const bool on_left = isOnChain(model, left_body, b), on_right = isOnChain(model, right_body, b);
    if (on_left != on_right) p.leg = on_left ? "left" : "right";
    out.bodies.push_back(p);
  }
  out.left_foot_body = left_body - base;
  out.right_foot_body = right_body - base;

  Workspace ws(model);
  for (std::size_t k = 0; k < q.size(); ++k) {
    if (q[k].size() != model.nq) {
      invalid("trajectory.q[" + std::to_string(k) + "]",
              "has " + std::to_string(q[k].size()) + " entries, the model has " +
                  std::to_string(model.nq) + " coordinates");
    }
    forwardKinematics(model, ws, q[k]);
    std::vector<Eigen::Vector3d> origins, coms;
    for (int b = base; b < static_cast<int>(model.bodies.size()); ++b) {
      const spatial::Placement<double>& X = ws.tree.worldMbody[b];
      origins.push_back(X.p);
      coms.push_back(X.R * model.bodies[b].inertia_B.com() + X.p);
    }
    out.origins.push_back(std::move(origins));
    out.coms.push_back(std::move(coms));
    out.left_foot.push_back(contactPosition(model, ws.tree, left));
    out.right_foot.push_back(contactPosition(model, ws.tree, right));
  }
  return out;
}

std::string stepPosesJson(const GaitJob& job, const std::string& result_json) {
  const Model& model = *job.model.model;
  const json result = json::parse(result_json, nullptr, false);
  if (result.is_discarded()) invalid("result", "not JSON");
  const json& gait = member(result, keys::kGait, "result");
  const json& trajectory = member(result, keys::kTrajectory, "result");
  const json& t = member(trajectory, keys::kT, "trajectory");
  const json& phase = member(trajectory, keys::kPhase, "trajectory");
  const json& q_json = member(trajectory, keys::kQ, "trajectory");
  if (!t.is_array() || !phase.is_array() || !q_json.is_array() || t.size() != q_json.size() ||
      phase.size() != q_json.size()) {
    invalid("trajectory", "t, phase and q must be arrays of one entry per sample");
  }
  std::vector<Eigen::VectorXd> q;
  q.reserve(q_json.size());
  for (std::size_t k = 0; k < q_json.size(); ++k) {
    const json& row = q_json[k];
    if (!row.is_array()) invalid("trajectory.q[" + std::to_string(k) + "]", "not an array");
    Eigen::VectorXd v(static_cast<Eigen::Index>(row.size()));
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (!row[i].is_number())
        invalid("trajectory.q[" + std::to_string(k) + "][" + std::to_string(i) + "]",
                "not a number");
      v(static_cast<Eigen::Index>(i)) = row[i].get<double>();
    }
    q.push_back(std::move(v));
  }
  const StepPoses poses = computeStepPoses(model, q);

  json bodies = json::array();
  for (const PoseBody& b : poses.bodies)
    bodies.push_back({{"link", b.link}, {"joint", b.joint}, {"parent", b.parent}, {"leg", b.leg}});
  json origins = json::array(), coms = json::array(), left = json::array(), right = json::array();
  for (std::size_t k = 0; k < q.size(); ++k) {
    json o = json::array(), c = json::array();
    for (std::size_t b = 0; b < poses.bodies.size(); ++b) {
      o.push_back(point(poses.origins[k][b]));
      c.push_back(point(poses.coms[k][b]));
    }
    origins.push_back(std::move(o));
    coms.push_back(std::move(c));
    left.push_back(point(poses.left_foot[k]));
    right.push_back(point(poses.right_foot[k]));
  }
  json gait_out;
  gait_out[keys::kStride] = member(gait, keys::kStride, "gait");
  gait_out[keys::kPeriod] = member(gait, keys::kPeriod, "gait");
  gait_out[keys::kSupportRatio] = member(gait, keys::kSupportRatio, "gait");
  gait_out[keys::kStance] = member(gait, keys::kStance, "gait");
  // A planar step lands at y = 0; a free-base result names its own offset.
  const json& lateral =
      gait.contains(keys::kLateralOffset) ? gait.at(keys::kLateralOffset) : json(0.0);
  if (!lateral.is_number()) invalid("gait.lateral_offset", "not a number");
  gait_out[keys::kLateralOffset] = lateral;

  json out;
  out["base"] = model.base == FloatingBase::kFree ? "free" : "planar";
  out["gait"] = gait_out;
  out["bodies"] = bodies;
  out["feet"] = {{"left", {{"body", poses.left_foot_body}, {"positions", left}}},
                 {"right", {{"body", poses.right_foot_body}, {"positions", right}}}};
  out[keys::kT] = t;
  out[keys::kPhase] = phase;
  out["origins"] = origins;
  out["coms"] = coms;
  // Names from the user's URDF may hold bytes that are not UTF-8: written as U+FFFD.
  return out.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

}  // namespace gaitopt::api
