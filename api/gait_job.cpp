#include "api/gait_job.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>

#include "api/json_fields.hpp"
#include "core/model/urdf_parser.hpp"

namespace gaitopt::api {
namespace {

using nlohmann::json;
using namespace json_fields;

constexpr const char* kLeftContact = "left_foot";
constexpr const char* kRightContact = "right_foot";

[[noreturn]] void failModel(const std::string& path, const std::string& problem) {
  fail(path, problem, "invalid_model");
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// The actuated joints on the path from the base link to a contact's body, base first.
std::vector<int> legJoints(const Model& model, int contact) {
  std::vector<int> joints;
  for (int b = model.contacts[contact].body; b >= 0; b = model.bodies[b].parent) {
    if (model.bodies[b].actuated) joints.push_back(model.bodies[b].coordinate);
  }
  std::reverse(joints.begin(), joints.end());
  return joints;
}

// One pair of mirror joints as given, with the path of the pair for messages.
struct MirrorEntry {
  std::string left, right, path;
};

// Checks the mirror map against the model and returns it as (left, right) pairs, each once,
// oriented so that the left foot's leg joint comes first: names must be actuated joints, the
// map one-to-one (a pair repeated in reverse is the same pair), and it must swap the two legs
// joint by joint from the base down.
std::vector<std::pair<std::string, std::string>> checkMirror(const Model& model,
                                                             const std::vector<MirrorEntry>& in,
                                                             const std::string& path) {
  const int na = model.n_actuated;
  std::vector<int> map(na, -1);
  std::vector<std::string> where(na);
  std::vector<std::pair<int, int>> pairs;
  for (const MirrorEntry& e : in) {
    int index[2];
    const std::string* names[2] = {&e.left, &e.right};
    for (int k = 0; k < 2; ++k) {
      index[k] = model.coordinateIndex(*names[k]);
      const std::string p = element(e.path, k);
      if (index[k] < 0) failModel(p, "unknown joint '" + *names[k] + "'");
      if (index[k] >= na) failModel(p, "'" + *names[k] + "' is not an actuated joint");
    }
    const int l = index[0], r = index[1];
    if (l == r) failModel(e.path, "maps '" + e.left + "' to itself (joints in no pair already do)");
    if (map[l] == r && map[r] == l) continue;  // the same pair again, or in reverse
    for (int j : {l, r}) {
      if (map[j] >= 0)
        failModel(path, "not a one-to-one map of the actuated joints: '" +
                            model.coordinate_names[j] + "' is in " + where[j] + " and " + e.path);
    }
    map[l] = r, map[r] = l;
    where[l] = where[r] = e.path;
    pairs.emplace_back(l, r);
  }
  for (int i = 0; i < na; ++i) {
    if (map[i] < 0) map[i] = i;
  }

  // The legs: joint k of the left leg (from the base) mirrors joint k of the right leg.
  const std::vector<int> left = legJoints(model, 0);
  const std::vector<int> right = legJoints(model, 1);
  if (left.size() != right.size()) {
    failModel("model.contacts", "the left foot's leg has " + std::to_string(left.size()) +
                                    " actuated joints and the right foot's " +
                                    std::to_string(right.size()) + ": no mirror map can swap them");
  }
  for (std::size_t k = 0; k < left.size(); ++k) {
    if (map[left[k]] == right[k]) continue;
    const std::string& l = model.coordinate_names[left[k]];
    const std::string& r = model.coordinate_names[right[k]];
    if (map[left[k]] == left[k])
      failModel(path, "not a mirror of the legs: '" + l + "' (left leg) is in no pair; it must " +
                          "map to '" + r + "'");
    failModel(path, "not a mirror of the legs: '" + l + "' (joint " + std::to_string(k + 1) +
                        " of the left leg) must map to '" + r + "' (joint " +
                        std::to_string(k + 1) + " of the right leg), not '" +
                        model.coordinate_names[map[left[k]]] + "'");
  }

  std::vector<std::pair<std::string, std::string>> out;
  for (auto [l, r] : pairs) {
    if (std::find(right.begin(), right.end(), l) != right.end()) std::swap(l, r);
    out.emplace_back(model.coordinate_names[l], model.coordinate_names[r]);
  }
  return out;
}

ContactSpec parseContact(const json& value, const std::string& path, const std::string& name,
                         const Model& model) {
  const Object c(value, path, {"link", "point"});
  ContactSpec spec;
  spec.name = name;
  spec.link = string(c.at("link"), c.pathOf("link"));
  if (model.linkIndex(spec.link) < 0) {
    std::vector<std::string> links;
    for (const LinkFrame& l : model.links) links.push_back(l.name);
    failModel(c.pathOf("link"),
              "unknown link '" + spec.link + "' (the URDF's links: " + joinNames(links) + ")");
  }
  spec.point_L = vector(c.at("point"), c.pathOf("point"), 3);
  return spec;
}

// A URDF job's model.
JobModel parseInlineModel(const Object& m) {
  JobModel out;
  out.urdf = string(m.at("urdf"), m.pathOf("urdf"));
  if (out.urdf.find_first_not_of(" \t\r\n") == std::string::npos)
    fail(m.pathOf("urdf"), "must be URDF text, got an empty string");
  if (m.has("base")) {
    const std::string base = string(m.at("base"), m.pathOf("base"));
    if (base == "free")
      fail(m.pathOf("base"), "the running problem needs a planar floating base, not \"free\"");
    if (base != "planar") fail(m.pathOf("base"), "must be \"planar\", got \"" + base + "\"");
  }
  ModelOptions options;
  options.base = FloatingBase::kPlanar;
  if (m.has("gravity")) options.gravity_W = vector(m.at("gravity"), m.pathOf("gravity"), 3);

  // First the URDF alone, so that its own errors are told apart from the contacts'.
  std::shared_ptr<const Model> bare;
  try {
    bare = parseUrdf(out.urdf, options);
  } catch (const ModelError& e) {
    if (e.code() == ModelError::Code::kBadOption && e.subject() == "gravity")
      failModel(m.pathOf("gravity"), e.what());
    if (e.code() == ModelError::Code::kBadInertia && e.subject() == "world")
      failModel("model",
                "no floating base: the URDF's root link is 'world', which holds the robot "
                "fixed; make the robot's own base link the root (gaitopt adds the floating "
                "base)");
    failModel(m.pathOf("urdf"), e.what());
  }
  if (bare->base_link == "world")
    failModel("model",
              "no floating base: the URDF fixes the robot to its root link 'world'; make the "
              "robot's own base link the root (gaitopt adds the floating base)");
  if (m.has("base_link")) {
    const std::string base_link = string(m.at("base_link"), m.pathOf("base_link"));
    if (base_link != bare->base_link)
      failModel(m.pathOf("base_link"),
                "the URDF's root link, which becomes the floating base, is '" + bare->base_link +
                    "', not '" + base_link + "'");
  }
  if (m.has("name")) {
    const std::string name = string(m.at("name"), m.pathOf("name"));
    if (name != bare->name)
      failModel(m.pathOf("name"), "the URDF's robot is '" + bare->name + "', not '" + name + "'");
  }

  const Object contacts(m.at("contacts"), m.pathOf("contacts"), {"left", "right"});
  out.left = parseContact(contacts.at("left"), contacts.pathOf("left"), kLeftContact, *bare);
  out.right = parseContact(contacts.at("right"), contacts.pathOf("right"), kRightContact, *bare);
  if (out.left.link == out.right.link)
    failModel(child(contacts.pathOf("right"), "link"),
              "the same link as the left foot's ('" + out.left.link + "')");
  options.contacts = {out.left, out.right};
  try {
    out.model = parseUrdf(out.urdf, options);
  } catch (const ModelError& e) {
    failModel(m.pathOf("contacts"), e.what());
  }

  for (const char* key : {"coordinates", "actuated"}) {
    if (!m.has(key)) continue;
    const std::vector<std::string> given = strings(m.at(key), m.pathOf(key));
    std::vector<std::string> names = out.model->coordinate_names;
    if (std::string(key) == "actuated") names.resize(out.model->n_actuated);
    if (given != names)
      failModel(m.pathOf(key), "does not match the URDF's, which are [" + joinNames(names) + "]");
  }

  const json& mirror = m.at("mirror");
  const std::string path = m.pathOf("mirror");
  if (!mirror.is_array())
    fail(path, "must be an array of [left joint, right joint] pairs, got " + typeName(mirror));
  std::vector<MirrorEntry> entries;
  for (std::size_t i = 0; i < mirror.size(); ++i) {
    const std::string p = element(path, i);
    if (!mirror[i].is_array() || mirror[i].size() != 2)
      fail(p, "must be a pair [left joint, right joint]");
    entries.push_back(
        {string(mirror[i][0], element(p, 0)), string(mirror[i][1], element(p, 1)), p});
  }
  out.mirror = checkMirror(*out.model, entries, path);
  return out;
}

JobModel parseBundledModel(const Object& m, const ModelCatalog& catalog) {
  const std::string name = string(m.at("bundled"), m.pathOf("bundled"));
  const BundledModel* entry = catalog.find(name);
  if (entry == nullptr) {
    std::vector<std::string> names;
    for (const BundledModel& b : catalog.models()) names.push_back(b.name);
    fail(m.pathOf("bundled"), "no bundled model '" + name + "' (bundled: " + joinNames(names) + ")",
         "unknown_model");
  }
  if (entry->base != FloatingBase::kPlanar)
    failModel(m.pathOf("bundled"), "'" + name +
                                       "' has a free floating base; the running problem needs a "
                                       "planar one");
  JobModel out;
  out.bundled = name;
  try {
    out.urdf = catalog.urdf(*entry);
    out.model = catalog.build(*entry);
  } catch (const ApiError& e) {
    failModel(m.pathOf("bundled"), e.what());
  }
  out.left = entry->left_foot;
  out.right = entry->right_foot;
  std::vector<MirrorEntry> entries;
  for (std::size_t i = 0; i < entry->mirror.size(); ++i)
    entries.push_back({entry->mirror[i].first, entry->mirror[i].second,
                       "catalog " + name + ".mirror." + entry->mirror[i].first});
  out.mirror = checkMirror(*out.model, entries, m.pathOf("bundled"));
  return out;
}

JobModel parseModel(const json& value, const ModelCatalog& catalog) {
  if (!value.is_object()) fail("model", "must be an object, got " + typeName(value));
  if (value.contains("bundled")) {
    for (const auto& item : value.items()) {
      if (item.key() != "bundled")
        fail(child("model", item.key()),
             "not allowed with \"bundled\" (a bundled model's URDF, contacts and mirror map "
             "come from the catalog)");
    }
    return parseBundledModel(Object(value, "model", {"bundled"}), catalog);
  }
  if (!value.contains("urdf"))
    fail("model", "must give \"bundled\" (a bundled model's name) or \"urdf\" (URDF text)");
  return parseInlineModel(Object(value, "model",
                                 {"urdf", "base", "base_link", "gravity", "contacts", "mirror",
                                  "name", "coordinates", "actuated"}));
}

void parseGait(const json& value, GaitJob& job) {
  const Object g(value, "gait", {"stride", "period", "stance", "support_ratio"});
  job.stride = number(g.at("stride"), g.pathOf("stride"));
  if (!(job.stride > 0.0)) fail(g.pathOf("stride"), "must be > 0 [m]");
  job.period = number(g.at("period"), g.pathOf("period"));
  if (!(job.period > 0.0)) fail(g.pathOf("period"), "must be > 0 [s]");
  if (g.has("stance")) {
    job.stance = string(g.at("stance"), g.pathOf("stance"));
    if (job.stance != "left" && job.stance != "right")
      fail(g.pathOf("stance"), "must be \"left\" or \"right\"");
  }
  if (g.has("support_ratio")) {
    const double alpha = number(g.at("support_ratio"), g.pathOf("support_ratio"));
    if (!(alpha > 0.0 && alpha < 1.0))
      fail(g.pathOf("support_ratio"), "must lie strictly inside (0, 1)");
    job.solver.fixed_support_ratio = alpha;
  }
}

// The enum value whose JSON name (`name`, the same function the result writer uses) is the
// string at `path`; fails listing the names ("must be \"a\", \"b\" or \"c\", got \"x\"").
template <typename E, std::size_t N>
E named(const json& value, const std::string& path, const std::array<E, N>& values,
        const char* (*name)(E)) {
  const std::string given = string(value, path);
  std::string names;
  for (std::size_t i = 0; i < N; ++i) {
    if (given == name(values[i])) return values[i];
    names.append(i == 0 ? "" : i + 1 == N ? " or " : ", ").append("\"").append(name(values[i]));
    names.append("\"");
  }
  fail(path, "must be " + names + ", got \"" + given + "\"");
}

constexpr std::array kCostTypes = {CostType::kNetWork, CostType::kPositiveWork,
                                   CostType::kTorqueSquared};
constexpr std::array kMinimizers = {MinimizerType::kLbfgs, MinimizerType::kConjugateGradient};

void parseCost(const json& value, CostOptions& cost) {
  const Object c(value, "cost", {"type", "smoothing_W"});
  if (c.has("type")) cost.type = named(c.at("type"), c.pathOf("type"), kCostTypes, costTypeName);
  if (c.has("smoothing_W")) {
    if (cost.type != CostType::kPositiveWork)
      fail(c.pathOf("smoothing_W"), "applies to the \"positive_work\" cost only");
    cost.smoothing_W = number(c.at("smoothing_W"), c.pathOf("smoothing_W"));
    if (!(cost.smoothing_W > 0.0)) fail(c.pathOf("smoothing_W"), "must be > 0 [W]");
  }
}

void parseSolver(const json& value, GaitSolverOptions& o) {
  const Object s(value, "solver",
                 {"nodes", "minimizer", "torque_weight", "control_scale_Nm", "continuity_tolerance",
                  "gradient_tolerance", "function_tolerance", "max_iterations", "max_time_seconds",
                  "max_corrections", "integration_tolerance", "adjoint_tolerance", "restoration"});
  auto num = [&](const char* key, double& out) {
    if (s.has(key)) out = number(s.at(key), s.pathOf(key));
  };
  auto integ = [&](const char* key, int& out) {
    if (s.has(key)) out = integer(s.at(key), s.pathOf(key));
  };
  integ("nodes", o.nodes);
  if (s.has("minimizer"))
    o.minimizer = named(s.at("minimizer"), s.pathOf("minimizer"), kMinimizers, minimizerName);
  num("torque_weight", o.torque_weight);
  num("control_scale_Nm", o.control_scale_Nm);
  num("continuity_tolerance", o.continuity_tolerance);
  num("gradient_tolerance", o.gradient_tolerance);
  num("function_tolerance", o.function_tolerance);
  integ("max_iterations", o.max_iterations);
  num("max_time_seconds", o.max_time_seconds);
  integ("max_corrections", o.max_corrections);
  num("integration_tolerance", o.integration_tolerance);
  num("adjoint_tolerance", o.adjoint_tolerance);
  if (s.has("restoration")) {
    const Object r(s.at("restoration"), s.pathOf("restoration"),
                   {"max_iterations", "tolerance", "initial_damping", "max_time_seconds",
                    "velocity_row_scale_s"});
    RestorationOptions& ro = o.restoration;
    if (r.has("max_iterations"))
      ro.max_iterations = integer(r.at("max_iterations"), r.pathOf("max_iterations"));
    if (r.has("tolerance")) {
      ro.tolerance = number(r.at("tolerance"), r.pathOf("tolerance"));
      if (!(ro.tolerance > 0.0)) fail(r.pathOf("tolerance"), "must be > 0");
    }
    if (r.has("initial_damping"))
      ro.initial_damping = number(r.at("initial_damping"), r.pathOf("initial_damping"));
    if (r.has("max_time_seconds")) {
      ro.max_time_seconds = number(r.at("max_time_seconds"), r.pathOf("max_time_seconds"));
      if (!(ro.max_time_seconds > 0.0)) fail(r.pathOf("max_time_seconds"), "must be > 0 [s]");
    }
    if (r.has("velocity_row_scale_s")) {
      ro.velocity_row_scale_s =
          number(r.at("velocity_row_scale_s"), r.pathOf("velocity_row_scale_s"));
      if (!(ro.velocity_row_scale_s >= 0.0))
        fail(r.pathOf("velocity_row_scale_s"), "must be >= 0 [s] (0: T / 5)");
    }
  }
}

// The solver's own check, its "field: problem" turned into the job's path.
void validateSolver(const GaitSolverOptions& o) {
  const std::string error = o.validate();
  if (error.empty()) return;
  const std::size_t colon = error.find(':');
  const std::string field = error.substr(0, colon);
  const std::string problem =
      colon == std::string::npos ? error : error.substr(colon + 1 + (error[colon + 1] == ' '));
  if (field.rfind("cost.", 0) == 0) fail(field, problem);
  if (field.rfind("physical.", 0) == 0) fail("constraints." + field.substr(9), problem);
  fail("solver." + field, problem);
}

PhysicalConstraints parseConstraints(const json& value, const Model& model) {
  const Object c(value, "constraints",
                 {"normal_force", "friction", "foot_clearance", "torque_limits", "velocity_limits",
                  "friction_coefficient", "weight", "margin"});
  PhysicalConstraints p;
  auto flag = [&](const char* key, bool& out) {
    if (c.has(key)) out = boolean(c.at(key), c.pathOf(key));
  };
  flag("normal_force", p.normal_force);
  flag("friction", p.friction);
  flag("foot_clearance", p.foot_clearance);
  flag("torque_limits", p.torque_limits);
  flag("velocity_limits", p.velocity_limits);
  if (c.has("friction_coefficient")) {
    p.friction_coefficient = number(c.at("friction_coefficient"), c.pathOf("friction_coefficient"));
    if (!(p.friction_coefficient > 0.0)) fail(c.pathOf("friction_coefficient"), "must be > 0");
  }
  if (c.has("weight")) {
    p.weight = number(c.at("weight"), c.pathOf("weight"));
    if (!(p.weight > 0.0)) fail(c.pathOf("weight"), "must be > 0");
  }
  if (c.has("margin")) {
    p.margin = number(c.at("margin"), c.pathOf("margin"));
    if (!(p.margin >= 0.0 && p.margin < 1.0)) fail(c.pathOf("margin"), "must be in [0, 1)");
  }
  // A limit switched on that no joint gives would silently constrain nothing.
  auto anyLimit = [&](double JointLimits::*field) {
    for (const Body& b : model.bodies) {
      if (b.actuated && b.limits.*field > 0.0) return true;
    }
    return false;
  };
  if (p.torque_limits && !anyLimit(&JointLimits::effort))
    fail(c.pathOf("torque_limits"), "no actuated joint of the URDF gives an effort limit");
  if (p.velocity_limits && !anyLimit(&JointLimits::velocity))
    fail(c.pathOf("velocity_limits"), "no actuated joint of the URDF gives a velocity limit");
  return p;
}

void parseInitialGuess(const json& value, const Model& model, GaitJob& job) {
  const std::string path = "initial_guess";
  if (value.is_object() && value.contains("support_ratio")) {
    const Object g(value, path, {"support_ratio"});
    job.initial_support_ratio = number(g.at("support_ratio"), g.pathOf("support_ratio"));
    if (!(job.initial_support_ratio > 0.0 && job.initial_support_ratio < 1.0))
      fail(g.pathOf("support_ratio"), "must lie strictly inside (0, 1)");
    return;
  }
  const Object g(value, path, {"z0p", "V", "nodes"});
  const int ns = model.n_support(), nq = model.nq, na = model.n_actuated;
  GaitSolution s;
  s.z0p = vector(g.at("z0p"), g.pathOf("z0p"), ns + nq + 1);
  const double alpha = s.z0p(ns + nq);
  if (!(alpha > 0.0 && alpha < 1.0))
    fail(element(g.pathOf("z0p"), ns + nq), "the support ratio must lie strictly inside (0, 1)");
  const json& V = g.at("V");
  const std::string vpath = g.pathOf("V");
  if (!V.is_array() || V.size() < 2)
    fail(vpath, "must be an array of >= 2 control nodes, each " + std::to_string(2 * na) +
                    " torques (support then flight) [N m]");
  s.V.resize(static_cast<Eigen::Index>(V.size()), 2 * na);
  for (std::size_t i = 0; i < V.size(); ++i)
    s.V.row(static_cast<Eigen::Index>(i)) = vector(V[i], element(vpath, i), 2 * na).transpose();
  if (g.has("nodes")) {
    const int nodes = integer(g.at("nodes"), g.pathOf("nodes"));
    if (nodes != s.V.rows())
      fail(g.pathOf("nodes"),
           "is " + std::to_string(nodes) + " but V has " + std::to_string(s.V.rows()) + " rows");
  }
  job.initial_guess = std::move(s);
}

}  // namespace

GaitJob parseJob(const std::string& json_text, const ModelCatalog& catalog) {
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::parse_error& e) {
    fail("", std::string("the job is not valid JSON: ") + e.what(), "invalid_json");
  }
  const Object top(doc, "",
                   {"model", "gait", "cost", "solver", "constraints", "samples", "initial_guess"});
  GaitJob job;
  job.model = parseModel(top.at("model"), catalog);
  parseGait(top.at("gait"), job);
  if (top.has("cost")) parseCost(top.at("cost"), job.solver.cost);
  if (top.has("solver")) parseSolver(top.at("solver"), job.solver);
  if (top.has("constraints"))
    job.solver.physical = parseConstraints(top.at("constraints"), *job.model.model);
  validateSolver(job.solver);
  if (top.has("samples")) {
    job.samples = integer(top.at("samples"), "samples");
    if (job.samples < GaitJob::kMinSamples || job.samples > GaitJob::kMaxSamples)
      fail("samples", "must be in [" + std::to_string(GaitJob::kMinSamples) + ", " +
                          std::to_string(GaitJob::kMaxSamples) + "]");
  }
  if (top.has("initial_guess")) parseInitialGuess(top.at("initial_guess"), *job.model.model, job);
  makeProblem(job);  // whatever the core checks besides
  return job;
}

GaitProblem makeProblem(const GaitJob& job) {
  const std::string model_field = job.model.bundled.empty() ? "model" : "model.bundled";
  try {
    return makeGaitProblem(job.model.model, job.stanceContact(), job.landingContact(),
                           job.model.mirror, job.stride, job.period);
  } catch (const ProblemError& e) {
    const std::string& f = e.field();
    if (f == "model.base") fail(job.model.bundled.empty() ? "model.base" : model_field, e.what());
    if (f == "gait.stride" || f == "gait.period") fail(f, e.what());
    if (f == "mirror") failModel(model_field == "model" ? "model.mirror" : model_field, e.what());
    if (f == "contacts")
      failModel(model_field == "model" ? "model.contacts" : model_field, e.what());
    fail(f, e.what());
  } catch (const ModelError& e) {
    failModel(
        model_field == "model"
            ? (e.code() == ModelError::Code::kUnknownJoint ? "model.mirror" : "model.contacts")
            : model_field,
        e.what());
  }
}

GaitSolution initialGuess(const GaitJob& job, const GaitProblem& problem) {
  if (!job.initial_guess) {
    const double alpha = job.solver.fixed_support_ratio > 0.0 ? job.solver.fixed_support_ratio
                                                              : job.initial_support_ratio;
    return defaultInitialGuess(problem, job.solver.nodes, alpha);
  }
  GaitSolution s = *job.initial_guess;
  if (s.V.rows() != job.solver.nodes) s.V = resampleControls(s.V, job.solver.nodes);
  return s;
}

const char* costTypeName(CostType type) {
  switch (type) {
    case CostType::kNetWork:
      return "net_work";
    case CostType::kPositiveWork:
      return "positive_work";
    case CostType::kTorqueSquared:
      return "torque_squared";
  }
  return "unknown";
}

const char* minimizerName(MinimizerType type) {
  return type == MinimizerType::kLbfgs ? "lbfgs" : "cg";
}

}  // namespace gaitopt::api
