#include "api/gait_job.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>

#include "api/json_fields.hpp"
#include "api/problem_fields.hpp"
#include "api/result_keys.hpp"
#include "core/model/urdf_parser.hpp"

namespace gaitopt::api {
namespace {

using nlohmann::json;
using namespace json_fields;

constexpr const char* kLeftContact = "left_foot";
constexpr const char* kRightContact = "right_foot";
constexpr double kDefaultSupportRatio = 0.7;  // of the default guess when the job gives none

[[noreturn]] void failModel(const std::string& path, const std::string& problem) {
  fail(path, problem, "invalid_model");
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// K's pairs as a job names them: each once, the left foot's leg joint first, in the order of
// their first joint in theta.
std::vector<std::pair<std::string, std::string>> mirrorPairs(const GaitProblem& problem,
                                                             int left_contact) {
  const Model& model = *problem.model;
  const std::vector<int> left_leg = legJoints(model, left_contact);
  std::vector<std::pair<std::string, std::string>> out;
  for (int j = 0; j < model.n_actuated; ++j) {
    int a = j, b = problem.mirror[j];
    if (b <= a) continue;  // itself, or listed with its partner already
    if (std::find(left_leg.begin(), left_leg.end(), b) != left_leg.end()) std::swap(a, b);
    out.emplace_back(model.coordinate_names[a], model.coordinate_names[b]);
  }
  return out;
}

ContactSpec parseContact(const json& value, const std::string& path, const std::string& name) {
  const Object c(value, path, {"link", "point"});
  ContactSpec spec;
  spec.name = name;
  spec.link = string(c.at("link"), c.pathOf("link"));
  spec.point_L = vector(c.at("point"), c.pathOf("point"), 3);
  return spec;
}

// A job's model as parsed, with its mirror map as the job names it.
struct ParsedModel {
  JobModel model;
  std::vector<std::pair<std::string, std::string>> mirror;
};

// The mirror pairs of an inline model, checked for their shape only (the core checks the map).
std::vector<std::pair<std::string, std::string>> parseMirror(const json& mirror,
                                                             const std::string& path) {
  if (!mirror.is_array())
    fail(path, "must be an array of [left joint, right joint] pairs, got " + typeName(mirror));
  std::vector<std::pair<std::string, std::string>> pairs;
  for (std::size_t i = 0; i < mirror.size(); ++i) {
    const std::string p = element(path, i);
    if (!mirror[i].is_array() || mirror[i].size() != 2)
      fail(p, "must be a pair [left joint, right joint]");
    pairs.emplace_back(string(mirror[i][0], element(p, 0)), string(mirror[i][1], element(p, 1)));
  }
  return pairs;
}

// A URDF job's model.
ParsedModel parseInlineModel(const Object& m) {
  ParsedModel parsed;
  JobModel& out = parsed.model;
  out.urdf = string(m.at("urdf"), m.pathOf("urdf"));
  if (out.urdf.find_first_not_of(" \t\r\n") == std::string::npos)
    fail(m.pathOf("urdf"), "must be URDF text, got an empty string");
  ModelOptions options;
  if (m.has("base")) {
    const std::string base = string(m.at("base"), m.pathOf("base"));
    if (base != "planar" && base != "free")
      fail(m.pathOf("base"), "must be \"planar\" or \"free\", got \"" + base + "\"");
    options.base = base == "free" ? FloatingBase::kFree : FloatingBase::kPlanar;
  }
  if (m.has("gravity")) options.gravity_W = vector(m.at("gravity"), m.pathOf("gravity"), 3);
  const Object contacts(m.at("contacts"), m.pathOf("contacts"), {"left", "right"});
  out.left = parseContact(contacts.at("left"), contacts.pathOf("left"), kLeftContact);
  out.right = parseContact(contacts.at("right"), contacts.pathOf("right"), kRightContact);
  options.contacts = {out.left, out.right};
  try {
    out.model = parseUrdf(out.urdf, options);
  } catch (const ModelError& e) {
    using Code = ModelError::Code;
    if (e.code() == Code::kBadOption && e.subject() == "gravity")
      failModel(m.pathOf("gravity"), e.what());
    if (e.code() == Code::kBadInertia && e.subject() == "world")
      failModel("model",
                "no floating base: the URDF's root link is 'world', which holds the robot "
                "fixed; make the robot's own base link the root (gaitopt adds the floating "
                "base)");
    if (e.code() == Code::kUnknownLink && e.subject() == out.left.link)
      failModel(child(contacts.pathOf("left"), "link"), e.what());
    if (e.code() == Code::kUnknownLink && e.subject() == out.right.link)
      failModel(child(contacts.pathOf("right"), "link"), e.what());
    failModel(m.pathOf("urdf"), e.what());
  }
  const Model& model = *out.model;
  if (model.base_link == "world")
    failModel("model",
              "no floating base: the URDF fixes the robot to its root link 'world'; make the "
              "robot's own base link the root (gaitopt adds the floating base)");
  if (m.has("base_link")) {
    const std::string base_link = string(m.at("base_link"), m.pathOf("base_link"));
    if (base_link != model.base_link)
      failModel(m.pathOf("base_link"),
                "the URDF's root link, which becomes the floating base, is '" + model.base_link +
                    "', not '" + base_link + "'");
  }
  if (m.has("name")) {
    const std::string name = string(m.at("name"), m.pathOf("name"));
    if (name != model.name)
      failModel(m.pathOf("name"), "the URDF's robot is '" + model.name + "', not '" + name + "'");
  }
  for (const char* key : {"coordinates", "actuated"}) {
    if (!m.has(key)) continue;
    const std::vector<std::string> given = strings(m.at(key), m.pathOf(key));
    std::vector<std::string> names = model.coordinate_names;
    if (std::string(key) == "actuated") names.resize(model.n_actuated);
    if (given != names)
      failModel(m.pathOf(key), "does not match the URDF's, which are [" + joinNames(names) + "]");
  }
  parsed.mirror = parseMirror(m.at("mirror"), m.pathOf("mirror"));
  return parsed;
}

ParsedModel parseBundledModel(const Object& m, const ModelCatalog& catalog) {
  const std::string name = string(m.at("bundled"), m.pathOf("bundled"));
  const BundledModel* entry = catalog.find(name);
  if (entry == nullptr) {
    std::vector<std::string> names;
    for (const BundledModel& b : catalog.models()) names.push_back(b.name);
    fail(m.pathOf("bundled"), "no bundled model '" + name + "' (bundled: " + joinNames(names) + ")",
         "unknown_model");
  }
  ParsedModel parsed;
  JobModel& out = parsed.model;
  out.bundled = name;
  try {
    out.urdf = catalog.urdf(*entry);
    out.model = catalog.build(*entry);
  } catch (const ApiError& e) {
    failModel(m.pathOf("bundled"), e.what());
  }
  out.left = entry->left_foot;
  out.right = entry->right_foot;
  parsed.mirror = entry->mirror;
  return parsed;
}

ParsedModel parseModel(const json& value, const ModelCatalog& catalog) {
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

void parseGait(const json& value, GaitSpec& spec, GaitJob& job) {
  const Object g(value, "gait", {"stride", "period", "stance", "support_ratio"});
  spec.stride = number(g.at("stride"), g.pathOf("stride"));
  spec.period = number(g.at("period"), g.pathOf("period"));
  if (g.has("stance")) {
    job.stance = string(g.at("stance"), g.pathOf("stance"));
    if (job.stance != "left" && job.stance != "right")
      fail(g.pathOf("stance"), "must be \"left\" or \"right\"");
  }
  if (g.has("support_ratio"))
    job.solver.fixed_support_ratio = number(g.at("support_ratio"), g.pathOf("support_ratio"));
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
  }
}

void parseSolver(const json& value, GaitSolverOptions& o) {
  const Object s(value, "solver",
                 {"nodes", "minimizer", "torque_weight", "control_scale_Nm", "continuity_tolerance",
                  "gradient_tolerance", "function_tolerance", "max_iterations", "max_time_seconds",
                  "max_corrections", "integration_tolerance", "adjoint_tolerance", "restoration"});
  auto num = [](const Object& o, const char* key, double& out) {
    if (o.has(key)) out = number(o.at(key), o.pathOf(key));
  };
  auto integ = [](const Object& o, const char* key, int& out) {
    if (o.has(key)) out = integer(o.at(key), o.pathOf(key));
  };
  integ(s, "nodes", o.nodes);
  if (s.has("minimizer"))
    o.minimizer = named(s.at("minimizer"), s.pathOf("minimizer"), kMinimizers, minimizerName);
  num(s, "torque_weight", o.torque_weight);
  num(s, "control_scale_Nm", o.control_scale_Nm);
  num(s, "continuity_tolerance", o.continuity_tolerance);
  num(s, "gradient_tolerance", o.gradient_tolerance);
  num(s, "function_tolerance", o.function_tolerance);
  integ(s, "max_iterations", o.max_iterations);
  num(s, "max_time_seconds", o.max_time_seconds);
  integ(s, "max_corrections", o.max_corrections);
  num(s, "integration_tolerance", o.integration_tolerance);
  num(s, "adjoint_tolerance", o.adjoint_tolerance);
  if (s.has("restoration")) {
    const Object r(s.at("restoration"), s.pathOf("restoration"),
                   {"max_iterations", "tolerance", "initial_damping", "max_time_seconds",
                    "velocity_row_scale_s"});
    RestorationOptions& ro = o.restoration;
    integ(r, "max_iterations", ro.max_iterations);
    num(r, "tolerance", ro.tolerance);
    num(r, "initial_damping", ro.initial_damping);
    num(r, "max_time_seconds", ro.max_time_seconds);
    num(r, "velocity_row_scale_s", ro.velocity_row_scale_s);
  }
}

PhysicalConstraints parseConstraints(const json& value) {
  const Object c(value, "constraints",
                 {"normal_force", "friction", "foot_clearance", "torque_limits", "velocity_limits",
                  "friction_coefficient", "weight", "margin"});
  PhysicalConstraints p;
  auto flag = [&](const char* key, bool& out) {
    if (c.has(key)) out = boolean(c.at(key), c.pathOf(key));
  };
  auto num = [&](const char* key, double& out) {
    if (c.has(key)) out = number(c.at(key), c.pathOf(key));
  };
  flag("normal_force", p.normal_force);
  flag("friction", p.friction);
  flag("foot_clearance", p.foot_clearance);
  flag("torque_limits", p.torque_limits);
  flag("velocity_limits", p.velocity_limits);
  num("friction_coefficient", p.friction_coefficient);
  num("weight", p.weight);
  num("margin", p.margin);
  return p;
}

// The job's initial_guess: a warm start, or the support ratio of the default guess.
struct InitialGuess {
  std::optional<GaitSolution> solution;
  std::optional<double> support_ratio;
};

// A warm start's arrays, checked for their shape (the core checks them against the problem).
InitialGuess parseInitialGuess(const json& value) {
  const std::string path = "initial_guess";
  InitialGuess out;
  if (value.is_object() && value.contains("support_ratio")) {
    const Object g(value, path, {"support_ratio"});
    out.support_ratio = number(g.at("support_ratio"), g.pathOf("support_ratio"));
    return out;
  }
  using namespace result_keys;  // a result's solution is an initial guess
  const Object g(value, path, {kZ0p, kControls, kNodes});
  GaitSolution s;
  s.z0p = vector(g.at(kZ0p), g.pathOf(kZ0p));
  const json& V = g.at(kControls);
  const std::string vpath = g.pathOf(kControls);
  if (!V.is_array() || V.empty() || !V[0].is_array())
    fail(vpath,
         "must be an array of control nodes, each an array of torques (support then "
         "flight) [N m]");
  const int columns = static_cast<int>(V[0].size());
  s.V.resize(static_cast<Eigen::Index>(V.size()), columns);
  for (std::size_t i = 0; i < V.size(); ++i)
    s.V.row(static_cast<Eigen::Index>(i)) = vector(V[i], element(vpath, i), columns).transpose();
  if (g.has(kNodes)) {
    const int nodes = integer(g.at(kNodes), g.pathOf(kNodes));
    if (nodes != s.V.rows())
      fail(g.pathOf(kNodes),
           "is " + std::to_string(nodes) + " but V has " + std::to_string(s.V.rows()) + " rows");
  }
  out.solution = std::move(s);
  return out;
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
  ParsedModel parsed = parseModel(top.at("model"), catalog);
  job.model = std::move(parsed.model);
  GaitSpec spec;
  spec.mirror = std::move(parsed.mirror);
  parseGait(top.at("gait"), spec, job);
  spec.stance = job.stance == "left" ? job.model.left.name : job.model.right.name;
  spec.landing = job.stance == "left" ? job.model.right.name : job.model.left.name;
  if (top.has("cost")) parseCost(top.at("cost"), job.solver.cost);
  if (top.has("solver")) parseSolver(top.at("solver"), job.solver);
  if (top.has("constraints")) job.solver.physical = parseConstraints(top.at("constraints"));
  if (top.has("samples")) job.sampler.samples = integer(top.at("samples"), "samples");
  job.sampler.integration_tolerance = job.solver.integration_tolerance;
  job.sampler.friction_coefficient = job.solver.physical.friction_coefficient;
  const InitialGuess guess =
      top.has("initial_guess") ? parseInitialGuess(top.at("initial_guess")) : InitialGuess{};

  // The physics, by the core.
  const bool bundled = !job.model.bundled.empty();
  try {
    job.problem = makeGaitProblem(job.model.model, spec);
    job.solver.validate(*job.model.model);
    job.sampler.validate();
    if (guess.solution) {
      job.start = *guess.solution;
      job.warm_start = true;
      checkSolution(job.problem, job.start, ProblemField::kInitialGuess);
    } else {
      job.start = defaultInitialGuess(job.problem, job.solver.nodes,
                                      job.solver.fixed_support_ratio.value_or(
                                          guess.support_ratio.value_or(kDefaultSupportRatio)));
    }
  } catch (const ProblemError& e) {
    throwJobError(e, bundled);
  } catch (const ModelError& e) {
    throwJobError(e, bundled);
  }
  job.model.mirror = mirrorPairs(job.problem, job.model.model->requireContactIndex(kLeftContact));
  return job;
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
