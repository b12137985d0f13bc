// The result JSON of a solved job (api/openapi.yaml, components.schemas.Result): one running
// step, t in [0, T] in real time, densely sampled. SI units and radians; JSON numbers only,
// never NaN or infinity (a non-finite value is an error, not written).
//
// Top-level keys, in this order:
//   model:       {"name", "urdf" (the text used), "base": "planar" | "free", "base_link",
//                 "coordinates" (names of q: the URDF's movable joints, then the base's:
//                 base_pitch, base_x, base_z planar; base_yaw, base_pitch, base_roll, base_x,
//                 base_y, base_z free, with R_WB = Rz(yaw) Ry(pitch) Rx(roll)), "actuated"
//                 (names of tau), "contacts": {"left": {"link", "point" [m, link frame]},
//                 "right": ...}, "mirror" ([a, b] pairs of joint names, each pair in both
//                 directions), "mirror_negate" (free base, or when not empty: joints whose
//                 sign flips under the reflection, after the swap), "gravity" [m/s^2]}. It is
//                 a valid job `model` (api/gait_job.hpp), so a result can be rerun.
//   gait:        {"stride" [m], "period" [s], "support_ratio", "support_ratio_held",
//                 "stance": "left" | "right", "lateral_offset" [m] (free base: y of the
//                 landing point)}
//   trajectory:  {"t" [s], "phase" ("support" | "flight"), "q", "qd", "qdd" (per sample, one
//                 entry per coordinate [rad, m, /s, /s^2]; qd holds Euler-angle rates on a
//                 free base), "tau" [N m] and "power" [W] (per sample, one entry per actuated
//                 joint), "grf" (per sample the ground's force on the stance foot in world
//                 axes, [fx, fz] planar, [fx, fy, fz] free [N], so that H qdd + b = S^T tau +
//                 J_c^T grf; null in flight)}. Support samples from t = 0 (just after
//                 landing, the stance foot at the origin) to alpha T, then flight samples from
//                 alpha T to T (just before the next landing): the take-off instant appears
//                 twice.
//   impact:      at t = T in this step's labels: {"pre_qd", "post_qd" (nq), "impulse" [Fx, Fz]
//                 or [Fx, Fy, Fz] [N s] of the ground on the landing foot, "energy_loss_J"}
//   metrics:     {"energy_J", "mean_power_W", "cost_of_transport", "impact_loss_J",
//                 "abs_work_J", "joints": [{"joint", "peak_velocity" [rad/s], "peak_torque"
//                 [N m], "peak_power_positive" [W], "peak_power_negative" [W, <= 0],
//                 "mean_power" [W]}, ...] (actuated order), "left_right_mean": the same, each
//                 joint's figures averaged with its mirror joint's (the reference's Table 2)}
// World axes: x forward, y left, z up; gravity [0, 0, -9.81] by default. The next step starts
// from Reflect of this one's end (core/problem/gait_problem.hpp): joints swapped per mirror
// and mirror_negate, base_x -> base_x - stride, base_y -> -(base_y - lateral_offset),
// base_yaw -> -base_yaw, base_roll -> -base_roll; Reflect(q(T)) = q(0) and Reflect(post_qd) =
// qd(0).
//   validity:    {"ok", "checks": [{"name", "worst", "t", "limit", "ok", "detail"}, ...]}
//   convergence: the solver summary: {"termination", "converged", "message", "minimizer",
//                 "nodes", "iterations", "restoration_iterations", "evaluations": {"function",
//                 "gradient", "residual", "jacobian"}, "energy_J", "objective",
//                 "initial_residual", "residual", "initial_gradient_norm", "gradient_norm",
//                 "support_ratio", "histories": {"energy_J", "gradient_norm", "residual"},
//                 "times": {"forward_seconds", "adjoint_seconds", "jacobian_seconds",
//                 "line_search_seconds", "restoration_seconds", "total_seconds"}}
//   job:         the settings the step was solved with: {"cost", "solver", "constraints",
//                 "samples"} in the job's own format
//   solution:    {"nodes" M, "z0p" (nz0: support posture theta, phi at t = 0, pre-landing
//                 velocities qd at t = T, support ratio), "V" (M rows of 2N torques [N m],
//                 support then flight, at uniform nodes of the reflected time)}: a valid job
//                 `initial_guess`, to warm-start another job.
#pragma once

#include <string>

#include "api/api_error.hpp"
#include "api/gait_job.hpp"
#include "core/problem/gait_problem.hpp"
#include "core/result/step_result.hpp"
#include "core/solver/gait_solver.hpp"
#include "core/solver/initial_guess.hpp"

namespace gaitopt::api {

// The result JSON text of `job`'s step: objects indented by two spaces, each array of numbers on
// one line (so a trajectory has one line per sample). Throws ApiError("non_finite_result", PATH,
// ...) naming the first value that is NaN or infinite (e.g. "trajectory.qdd[17][3]") and
// ApiError("invalid_result", PATH, ...) when an array has the wrong length.
std::string writeResultJson(const GaitJob& job, const StepResult& step,
                            const GaitSolverSummary& summary, const GaitSolution& solution);

}  // namespace gaitopt::api
