// The default initial guess of a running step, built from the model alone (no tuning per
// robot): a scissor posture at landing, a ballistic flight, the joints swinging smoothly into
// the mirrored posture. On a free base the feet keep the lateral places of the start posture
// and the base starts level.
//
// Posture: every actuated joint at 0 moved inside its URDF limits by 10 % of the range (so a
// knee limited to [0, 2.5] rad starts bent at 0.25 rad), then the smallest change of the joints
// that puts, with the base upright, the stance foot d = S alpha / 2 in front of the base origin
// and the other foot d behind it, both at the height the start posture gives the stance foot.
// d is half the distance the body travels over the foot in support at the mean speed S / T.
// Pre-landing flight velocity: base forward at S / T [m/s] and down at g (1 - alpha) T / 2 (the
// landing speed of a flight of (1 - alpha) T that starts and ends at the same height), joints
// and pitch at rest. Controls (joint accelerations): the swing theta_0 -> K theta_0 with a
// smoothstep over the step, plus in support a transient that starts the joints at their
// post-impact velocity and decays (initial_guess.cpp).
#pragma once

#include <Eigen/Core>

#include "core/problem/gait_problem.hpp"

namespace gaitopt {

// An iterate of the solver: z0' (nz0; its last entry the support ratio alpha) and the control
// nodes V (M x 2N): the joint accelerations of both phases [rad/s^2].
// The largest |base_pitch| [rad] a guess or warm start on a free base may have (69 degrees).
inline constexpr double kMaxBasePitch = 1.2;

struct GaitSolution {
  Eigen::VectorXd z0p;
  Eigen::MatrixXd V;
};

// Throws ProblemError(field, ...) unless `solution` fits `problem`: z0' of nz0 finite entries
// with the support ratio strictly inside (0, 1), V finite with 2N columns and >= 2 rows.
// On a free base also |base_pitch| < kMaxBasePitch at landing: no running step comes near the
// Euler-angle singularity at +-pi/2, where H is singular.
// `field` says what the solution is to the caller (kInitialGuess, kSolution); the error's part
// is 0 for z0', 1 for V, its index the entry of z0' at fault.
void checkSolution(const GaitProblem& problem, const GaitSolution& solution, ProblemField field);

// The guess for `nodes` = M >= 2 control nodes and support ratio alpha; throws
// ProblemError(kInitialGuess, part 2) unless alpha lies in (0, 1).
GaitSolution defaultInitialGuess(const GaitProblem& problem, int nodes, double support_ratio = 0.7);

}  // namespace gaitopt
