// SVG figures of a solved step in the manner of the reference's Fig. 3-7: joint angles,
// velocities, torques and powers over t in [0, T] (one panel per left/right joint pair, right
// leg solid, left leg dashed, flight shaded, take-off marked), the ground force (each of its
// world components) and the base's coordinates (all six on a free base), and stick-figure
// snapshots drawn from forward kinematics from the side (x-z); on a free base also from the
// front (y-z, snapshots_front.svg) and the footprints and paths from above over two steps
// (footprints.svg).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/problem/gait_problem.hpp"
#include "core/result/step_result.hpp"

namespace gaitopt::api {

struct StepFigure {
  std::string file;  // e.g. "joint_angles.svg"
  std::string svg;
};

// The figures of `step` on `problem`, with the mirror pairs (left joint, right joint) that group
// the joints into panels; `title` heads every figure.
std::vector<StepFigure> stepFigures(const GaitProblem& problem, const StepResult& step,
                                    const std::vector<std::pair<std::string, std::string>>& mirror,
                                    const std::string& title);

// "hip" for ("left_hip", "right_hip"): the joint name without its side, or "a / b".
std::string pairName(const std::string& left, const std::string& right);

}  // namespace gaitopt::api
