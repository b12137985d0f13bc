// A gait job: what a user asks gaitopt to solve (robot, gait, cost, solver options, physical
// constraints, sampling, optional warm start), parsed from JSON and validated completely before
// it runs. Every error is an ApiError whose field is the JSON path of the offending value
// ("gait.stride", "model.contacts.left.link", "solver.nodes", "initial_guess.V[3]") and whose
// message starts with that path.
//
// The job's JSON (api/openapi.yaml, components.schemas.Job); every key except `model` and
// `gait` is optional, unknown keys are errors. SI units and radians throughout.
//
//   model:        {"bundled": NAME, "base": "planar" | "free" (optional, one of the bases the
//                 catalog lists, default its first)}, a model of models/catalog.json (its
//                 contacts and mirror map come from the catalog), or an inline URDF:
//                 {"urdf": TEXT,
//                  "base": "planar" | "free",       (optional, default planar)
//                  "base_link": NAME,               (optional check: the URDF's root link)
//                  "gravity": [gx, gy, gz],         (optional [m/s^2], default [0, 0, -9.81])
//                  "contacts": {"left":  {"link": NAME, "point": [x, y, z]},   (link frame [m])
//                               "right": {"link": NAME, "point": [x, y, z]}},
//                  "mirror": [[LEFT_JOINT, RIGHT_JOINT], ...],
//                  "mirror_negate": [JOINT, ...],   (optional: joints the reflection negates)
//                  "name", "coordinates", "actuated": (optional checks against the URDF)}
//                 A result's `model` object is a valid inline model, so a result can be rerun.
//   gait:         {"stride": S > 0 [m], "period": T > 0 [s], "stance": "left" | "right",
//                  "support_ratio": alpha in (0, 1), optional: held there instead of optimised,
//                  "lateral_offset": L [m], free base only: y of the landing point}
//   cost:         {"type": "net_work" | "positive_work" | "torque_squared",
//                  "smoothing_W": s > 0 [W] (positive work only)}
//   solver:       {"nodes", "minimizer": "lbfgs" | "cg", "torque_weight", "control_scale",
//                  "continuity_tolerance", "gradient_tolerance", "function_tolerance",
//                  "max_iterations", "max_time_seconds", "max_corrections",
//                  "integration_tolerance", "cost_tolerance", "adjoint_tolerance",
//                  "restoration": {"max_iterations", "tolerance", "initial_damping",
//                                  "max_time_seconds", "velocity_row_scale_s"}}
//                 (defaults and units: GaitSolverOptions, core/solver/gait_solver.hpp)
//   constraints:  {"normal_force", "friction", "foot_clearance", "torque_limits",
//                  "velocity_limits", "joint_limits": booleans (default false),
//                  "friction_coefficient": mu > 0, "weight" > 0, "margin" in [0, 1)
//                  (core/problem/physical_constraints.hpp)}
//   samples:      samples of the result's trajectory over the step, default 500, in
//                 [StepSamplerOptions::kMinSamples, kMaxSamples]
//   initial_guess: a previous result's `solution` ({"z0p", "V", "nodes"}; V may have any
//                 number of rows >= 2, it is resampled to solver.nodes), or
//                 {"support_ratio": alpha in (0, 1)} for the default guess at that ratio.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "api/api_error.hpp"
#include "api/model_catalog.hpp"
#include "core/model/model.hpp"
#include "core/problem/gait_problem.hpp"
#include "core/problem/physical_constraints.hpp"
#include "core/result/step_sampler.hpp"
#include "core/solver/gait_solver.hpp"
#include "core/solver/initial_guess.hpp"

namespace gaitopt::api {

// The robot of a job, resolved: the URDF text and the Model built from it.
struct JobModel {
  std::string bundled;  // catalog name; empty for an inline URDF
  std::string urdf;     // the URDF text used (read from the catalog for a bundled model)
  std::shared_ptr<const Model> model;  // contacts left_foot then right_foot
  ContactSpec left;   // contact of the left foot: link and point in the link's frame [m]
  ContactSpec right;  // contact of the right foot
  // The left/right mirror map K (eq. 11) as (left joint, right joint) pairs, each pair once,
  // the left foot's leg joint first; joints in no pair map to themselves. Read off the
  // problem (mirrorPairs) once it is built.
  std::vector<std::pair<std::string, std::string>> mirror;
  // Actuated joints whose sign the reflection flips (after the swap), in theta's order.
  std::vector<std::string> mirror_negate;
};

struct GaitJob {
  JobModel model;
  std::string stance = "left";  // the support foot of the step: "left" or "right"
  // The step: the model, its feet, the mirror map, stride and period, checked by the core
  // (makeGaitProblem) when the job is parsed.
  GaitProblem problem;
  // Cost, minimiser, tolerances and the physical constraints (`physical`); `cancel` and
  // `callback` are left empty for the caller.
  GaitSolverOptions solver;
  // Threads of the solve (`solver.threads`): 1, or 2 to integrate the flight phase and the
  // support phase's second part on a second thread beside the support phase's first part
  // (api/phase_thread.hpp). The result is the same.
  int threads = 1;
  StepSamplerOptions sampler;  // samples of the returned trajectory over [0, T]
  // Where the solve starts: the job's warm start as given (solveGait resamples its controls to
  // solver.nodes; solver.warm_start is then set), or the default guess at the initial (or held)
  // support ratio.
  GaitSolution start;
};

// Parses and validates a job: its JSON shape here, every rule of the physics by the core
// (makeGaitProblem, GaitSolverOptions::validate, StepSamplerOptions::validate), whose
// errors come back naming the job's JSON path (api/problem_fields.hpp). Throws ApiError with
// code "invalid_json" (not JSON), "invalid_job" (a value out of range, of the wrong type,
// missing or unknown; the field is its JSON path), "invalid_model" (a URDF, contact or mirror
// map that does not make a running problem: field "model.urdf", "model.contacts...",
// "model.mirror..." or "model.bundled") or "unknown_model" (field "model.bundled").
GaitJob parseJob(const std::string& json_text, const ModelCatalog& catalog);

// The JSON names of the enums, as the job and the result use them.
const char* costTypeName(CostType type);        // "net_work", ...
const char* minimizerName(MinimizerType type);  // "lbfgs", "cg"
const char* baseName(FloatingBase base);        // "planar", "free"

}  // namespace gaitopt::api
