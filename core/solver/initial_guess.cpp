#include "core/solver/initial_guess.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/workspace.hpp"
#include "core/problem/landing_state.hpp"
#include "core/problem/problem_workspace.hpp"

namespace gaitopt {
namespace {

// The controls of the guess, joint accelerations, follow one smooth swing that carries the
// landing posture theta_0 to its reflection K theta_0 over the step:
//   theta(t) = theta_0 + (K theta_0 - theta_0) s(t / T) + v0 t exp(-t / decay) (support only),
// s(u) = 3 u^2 - 2 u^3, v0 the joints' velocity just after the impact and decay = alpha T / 3:
// the joints start where the impact sends them and meet the swing again well before take-off.
// Both phases then agree on the joints at take-off, and what the restoration has to make
// periodic is the unactuated base's motion alone (the body pivoting about its foot, drifting
// in flight).
void swingAccelerations(const GaitProblem& p, GaitSolution& guess) {
  const int na = p.model->n_actuated;
  const int M = static_cast<int>(guess.V.rows());
  const double alpha = guess.z0p(p.nz0() - 1);
  const double T = p.period;
  ProblemWorkspace ws(p);
  Eigen::VectorXd z0(p.nz);
  if (!landingState(p, ws, guess.z0p, z0, nullptr)) return;
  const Eigen::VectorXd delta = z0.segment(p.xf(), na) - z0.segment(p.xs(), na);
  const Eigen::VectorXd v0 = z0.segment(p.xsd(), na);
  const double decay = alpha * T / 3.0;
  for (int k = 0; k < M; ++k) {
    const double tau = static_cast<double>(k) / (M - 1);
    const double ts = alpha * T * tau;              // support: forward from the landing
    const double tf = T - (1.0 - alpha) * T * tau;  // flight: backward from the next one
    auto swing = [&](double t) { return delta * ((6.0 - 12.0 * t / T) / (T * T)); };
    guess.V.row(k).head(na) =
        (swing(ts) + v0 * ((ts / decay - 2.0) / decay * std::exp(-ts / decay))).transpose();
    guess.V.row(k).tail(na) = swing(tf).transpose();
  }
}

}  // namespace

GaitSolution defaultInitialGuess(const GaitProblem& p, int nodes, double support_ratio) {
  if (nodes < 2) throw std::invalid_argument("defaultInitialGuess: at least 2 nodes");
  if (!(support_ratio > 0.0 && support_ratio < 1.0))
    throw ProblemError(ProblemField::kInitialGuess,
                       "the support ratio must lie strictly inside (0, 1)", -1, 2);
  const Model& model = *p.model;
  const int na = model.n_actuated;
  Workspace ws(model);

  Eigen::VectorXd theta0 = Eigen::VectorXd::Zero(na);
  for (const Body& body : model.bodies) {
    if (!body.actuated || !body.limits.has_position_limits) continue;
    const double margin = 0.1 * (body.limits.upper - body.limits.lower);
    theta0(body.coordinate) =
        std::clamp(0.0, body.limits.lower + margin, body.limits.upper - margin);
  }
  Eigen::VectorXd x = Eigen::VectorXd::Zero(model.nq);
  x.head(na) = theta0;
  forwardKinematics(model, ws, x);
  const double height = contactPosition(model, ws.tree, p.stance).z();
  const double d = 0.5 * p.stride * support_ratio;

  // Minimum-norm Newton steps on the foot coordinates in the base frame: x and z of both feet,
  // and on a free base y too, kept where the start posture puts each foot.
  const int cd = model.contact_dim();
  const Eigen::Vector3d s_goal(d, contactPosition(model, ws.tree, p.stance).y(), height);
  const Eigen::Vector3d o_goal(-d, contactPosition(model, ws.tree, p.landing).y(), height);
  Eigen::VectorXd r(2 * cd);
  Eigen::MatrixXd J(2 * cd, na);
  for (int iteration = 0; iteration < 100; ++iteration) {
    forwardKinematics(model, ws, x);
    const Eigen::Vector3d stance = contactPosition(model, ws.tree, p.stance);
    const Eigen::Vector3d other = contactPosition(model, ws.tree, p.landing);
    for (int k = 0; k < cd; ++k) {
      const int axis = model.contactAxis(k);
      r(k) = s_goal(axis) - stance(axis);
      r(cd + k) = o_goal(axis) - other(axis);
    }
    if (r.norm() < 1e-12) break;
    J.topRows(cd) = contactJacobian(model, ws, p.stance).leftCols(na);
    J.bottomRows(cd) = contactJacobian(model, ws, p.landing).leftCols(na);
    // Damped and limited to 0.1 rad per step, so that the joints stay on the branch of the
    // start posture (knees keep their bend) instead of wrapping round.
    Eigen::VectorXd step =
        J.transpose() *
        (J * J.transpose() + 1e-4 * Eigen::MatrixXd::Identity(2 * cd, 2 * cd)).ldlt().solve(r);
    if (step.norm() > 0.1) step *= 0.1 / step.norm();
    x.head(na) += step;
  }

  GaitSolution guess;
  guess.z0p = Eigen::VectorXd::Zero(p.nz0());
  guess.z0p.head(na) = x.head(na);  // support posture at t = 0, pitch 0
  const double g = -model.gravity_W.z();
  const int vx = p.ns + model.coordinateIndex("base_x");
  const int vz = p.ns + model.coordinateIndex("base_z");
  guess.z0p(vx) = p.stride / p.period;
  guess.z0p(vz) = -0.5 * g * (1.0 - support_ratio) * p.period;
  guess.z0p(p.nz0() - 1) = support_ratio;
  guess.V = Eigen::MatrixXd::Zero(nodes, p.nv());
  swingAccelerations(p, guess);
  return guess;
}

void checkSolution(const GaitProblem& problem, const GaitSolution& solution, ProblemField field) {
  if (solution.z0p.size() != problem.nz0())
    throw ProblemError(field,
                       "z0' must have " + std::to_string(problem.nz0()) +
                           " entries (support posture, pre-landing velocity, support ratio), "
                           "not " +
                           std::to_string(solution.z0p.size()),
                       -1, 0);
  if (solution.V.cols() != problem.nv() || solution.V.rows() < 2)
    throw ProblemError(field,
                       "the controls must have " + std::to_string(problem.nv()) +
                           " columns (support then flight torques) and >= 2 rows",
                       -1, 1);
  if (!solution.z0p.allFinite() || !solution.V.allFinite())
    throw ProblemError(field, "z0' and the controls must be finite");
  const double alpha = solution.z0p(problem.nz0() - 1);
  if (!(alpha > 0.0 && alpha < 1.0))
    throw ProblemError(field, "the support ratio must lie strictly inside (0, 1)",
                       problem.nz0() - 1);
  if (problem.model->base == FloatingBase::kFree) {
    const int pitch = problem.model->coordinateIndex("base_pitch");
    if (!(std::abs(solution.z0p(pitch)) < kMaxBasePitch)) {
      char message[200];
      std::snprintf(message, sizeof(message),
                    "base_pitch at landing is %.3g rad, too near the Euler-angle singularity at "
                    "+-pi/2: |base_pitch| must stay below %.2g rad",
                    solution.z0p(pitch), kMaxBasePitch);
      throw ProblemError(field, message, pitch);
    }
  }
}

}  // namespace gaitopt
