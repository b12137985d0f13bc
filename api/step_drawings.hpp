// The drawings of a solved step (api/ internal, for stepFigures): the robot's stick figure from
// forward kinematics at nine instants, from the side or the front, and the footprints and
// paths seen from above; and the leg colours every figure shares.
#pragma once

#include <string>

#include "core/problem/gait_problem.hpp"
#include "core/result/step_result.hpp"

namespace gaitopt::api {

inline constexpr const char* kRightColor = "#c0392b";  // right leg: solid, as in the reference
inline constexpr const char* kLeftColor = "#1f5fa8";   // left leg: dashed
inline constexpr const char* kBodyColor = "#222222";

// The stick figures from the side (horizontal 0: x-z, the reference's Fig. 7) or from the
// front (1: y-z), in two rows: superimposed, then moved apart.
std::string snapshotsSvg(const std::string& title, const GaitProblem& problem,
                         const StepResult& step, int horizontal);

// The footprints and paths from above (x forward to the right, y up the page) over two steps:
// this step and the next, its reflection about the landing point.
std::string footprintsSvg(const std::string& title, const GaitProblem& problem,
                          const StepResult& step);

}  // namespace gaitopt::api
