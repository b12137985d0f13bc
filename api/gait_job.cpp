#include "api/gait_job.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>

#include "api/job_model_json.hpp"
#include "api/json_fields.hpp"
#include "api/problem_fields.hpp"
#include "api/result_keys.hpp"
#include "core/model/urdf_parser.hpp"

namespace gaitopt::api {
namespace {

using nlohmann::json;
using namespace json_fields;

constexpr double kDefaultSupportRatio = 0.7;  // of the default guess when the job gives none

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

void parseGait(const json& value, GaitSpec& spec, GaitJob& job) {
  const Object g(value, "gait", {"stride", "period", "stance", "support_ratio", "lateral_offset"});
  spec.stride = number(g.at("stride"), g.pathOf("stride"));
  spec.period = number(g.at("period"), g.pathOf("period"));
  if (g.has("lateral_offset"))
    spec.lateral_offset = number(g.at("lateral_offset"), g.pathOf("lateral_offset"));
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

void parseSolver(const json& value, GaitJob& job) {
  GaitSolverOptions& o = job.solver;
  const Object s(value, "solver",
                 {"nodes", "minimizer", "torque_weight", "control_scale", "continuity_tolerance",
                  "gradient_tolerance", "function_tolerance", "max_iterations", "max_time_seconds",
                  "max_corrections", "integration_tolerance", "cost_tolerance", "adjoint_tolerance",
                  "restoration", "threads"});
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
  num(s, "control_scale", o.control_scale);
  num(s, "continuity_tolerance", o.continuity_tolerance);
  num(s, "gradient_tolerance", o.gradient_tolerance);
  num(s, "function_tolerance", o.function_tolerance);
  integ(s, "max_iterations", o.max_iterations);
  num(s, "max_time_seconds", o.max_time_seconds);
  integ(s, "max_corrections", o.max_corrections);
  num(s, "integration_tolerance", o.integration_tolerance);
  num(s, "cost_tolerance", o.cost_tolerance);
  num(s, "adjoint_tolerance", o.adjoint_tolerance);
  integ(s, "threads", job.threads);
  if (job.threads != 1 && job.threads != 2) fail(s.pathOf("threads"), "must be 1 or 2");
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
                  "joint_limits", "friction_coefficient", "weight", "margin"});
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
  flag("joint_limits", p.joint_limits);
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
  if (V.size() > static_cast<std::size_t>(GaitSolverOptions::kMaxNodes))
    fail(vpath, "has " + std::to_string(V.size()) + " rows; at most " +
                    std::to_string(GaitSolverOptions::kMaxNodes) + " control nodes");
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
  const json doc = parseDocument(json_text, "the job");
  const Object top(doc, "",
                   {"model", "gait", "cost", "solver", "constraints", "samples", "initial_guess"});
  GaitJob job;
  ParsedModel parsed = parseJobModel(top.at("model"), catalog);
  job.model = std::move(parsed.model);
  GaitSpec spec;
  spec.mirror = std::move(parsed.mirror);
  spec.mirror_negate = std::move(parsed.mirror_negate);
  parseGait(top.at("gait"), spec, job);
  spec.stance = job.stance == "left" ? job.model.left.name : job.model.right.name;
  spec.landing = job.stance == "left" ? job.model.right.name : job.model.left.name;
  if (top.has("cost")) parseCost(top.at("cost"), job.solver.cost);
  if (top.has("solver")) parseSolver(top.at("solver"), job);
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
      job.solver.warm_start = true;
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
  for (int j = 0; j < job.model.model->n_actuated; ++j)
    if (job.problem.reflection_sign[j] < 0.0)
      job.model.mirror_negate.push_back(job.model.model->coordinate_names[j]);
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

const char* baseName(FloatingBase base) { return base == FloatingBase::kFree ? "free" : "planar"; }

const char* minimizerName(MinimizerType type) {
  return type == MinimizerType::kLbfgs ? "lbfgs" : "cg";
}

}  // namespace gaitopt::api
