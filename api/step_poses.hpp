// A result's stick figure: for every sample of its trajectory, where each moving URDF body's
// origin and centre of mass and the two feet are in the world, by forward kinematics on the
// job's own Model. So a viewer draws the robot from the solver's kinematics instead of
// re-implementing URDF in another language. gaitoptd serves it as GET /v1/jobs/{id}/poses
// (api/openapi.yaml, schemas.Poses); the web page (server/web) animates it.
//
// The JSON (numbers in metres, rounded to 1 um, world axes: x forward, y left, z up):
//   base:     "planar" | "free"
//   gait:     {"stride", "period", "support_ratio", "stance", "lateral_offset"} of the result
//             (lateral_offset 0 when the result has none: a planar step lands at y = 0)
//   bodies:   [{"link", "joint", "parent", "leg"}, ...]: the moving bodies, base link first,
//             parents before children; parent is an index into bodies (-1: the base link);
//             leg is "left" / "right" on the chain from the base to that foot, else ""
//   feet:     {"left": {"body", "positions"}, "right": ...}: the body carrying the foot and
//             its point per sample [[x, y, z], ...]
//   t, phase: the result's sample times [s] and phases, copied
//   origins:  per sample, per body [x, y, z] of the body's frame origin (its joint)
//   coms:     per sample, per body [x, y, z] of its centre of mass (merged fixed links in)
// Several steps in a row: step k + 1 is step k with left and right swapped, shifted forward by
// the stride (and, on a free base, reflected about the landing point: y -> L - y, L the
// lateral offset), as gaitopt-play streams them.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "api/api_error.hpp"
#include "api/gait_job.hpp"
#include "core/model/model.hpp"

namespace gaitopt::api {

struct PoseBody {
  std::string link;   // URDF link of the body
  std::string joint;  // the joint that moves it; the base link's is its last base coordinate
  int parent = -1;    // index into StepPoses::bodies; -1 for the base link
  std::string leg;    // "left", "right" (the chain from the base to that foot), or ""
};

struct StepPoses {
  std::vector<PoseBody> bodies;  // the base link's body first; the base's virtual bodies left out
  int left_foot_body = -1;       // index into bodies of the body carrying the left foot
  int right_foot_body = -1;
  std::vector<std::vector<Eigen::Vector3d>> origins;  // [sample][body], world [m]
  std::vector<std::vector<Eigen::Vector3d>> coms;     // [sample][body], world [m]
  std::vector<Eigen::Vector3d> left_foot;             // [sample], world [m]
  std::vector<Eigen::Vector3d> right_foot;
};

// The poses at each configuration of `q` (nq entries each) of `model`, whose contacts are
// named left_foot and right_foot (as parseJob builds it). Throws ApiError("invalid_result")
// for a configuration of the wrong size.
StepPoses computeStepPoses(const Model& model, const std::vector<Eigen::VectorXd>& q);

// The poses JSON (above) of the result JSON `result_json` of `job` (the job's parse of the
// spec the result was solved from). Throws ApiError("invalid_result", PATH, ...) when the
// result does not fit the job's model.
std::string stepPosesJson(const GaitJob& job, const std::string& result_json);

}  // namespace gaitopt::api
