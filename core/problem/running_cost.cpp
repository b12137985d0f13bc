#include "core/problem/running_cost.hpp"

#include <cmath>

#include "core/problem/bolza_dynamics.hpp"

namespace gaitopt {
namespace {

// Per-joint cost c(P_i) of the joint powers P = theta_d .* n, summed, and its derivative.
double jointPowerCost(const CostOptions& cost, double power, double* slope) {
  if (cost.type == CostType::kPositiveWork) {
    const double root = std::sqrt(power * power + cost.smoothing_W * cost.smoothing_W);
    *slope = 0.5 * (1.0 + power / root);
    return 0.5 * (power + root);
  }
  *slope = 1.0;
  return power;
}

}  // namespace

double runningCost(const GaitProblem& p, const CostOptions& cost, ProblemWorkspace& ws,
                   const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::VectorXd* dz,
                   Eigen::VectorXd* dv, Phases phases) {
  const int na = p.model->n_actuated;
  const double alpha = z(p.alpha());
  const double weight[2] = {alpha * p.period, (1.0 - alpha) * p.period};
  const int rate_offset[2] = {p.xsd(), p.xfd()};
  const Eigen::VectorXd* torques[2] = {&ws.support.n, &ws.flight.n};
  if (dz != nullptr) dz->setZero();
  if (dv != nullptr) dv->setZero();
  double phase_cost[2] = {0.0, 0.0};
  const Phases phase_of[2] = {Phases::kSupport, Phases::kFlight};
  for (int phase = 0; phase < 2; ++phase) {
    if (!covers(phases, phase_of[phase])) continue;
    for (int i = 0; i < na; ++i) {
      const double rate = z(rate_offset[phase] + i);
      const double torque = (*torques[phase])(i);
      double d_rate, d_torque;
      if (cost.type == CostType::kTorqueSquared) {
        phase_cost[phase] += torque * torque;
        d_rate = 0.0;
        d_torque = 2.0 * torque;
      } else {
        double slope;
        phase_cost[phase] += jointPowerCost(cost, rate * torque, &slope);
        d_rate = slope * torque;
        d_torque = slope * rate;
      }
      if (dz != nullptr) (*dz)(rate_offset[phase] + i) = weight[phase] * d_rate;
      ws.torque_slope(phase * na + i) = weight[phase] * d_torque;
    }
  }
  if (dz != nullptr) (*dz)(p.alpha()) = p.period * (phase_cost[0] - phase_cost[1]);
  if (dz != nullptr || dv != nullptr) chainThroughTorques(p, ws, dz, dv, phases);
  return weight[0] * phase_cost[0] + weight[1] * phase_cost[1];
}

double torqueRegularisation(const GaitProblem& p, double rho, ProblemWorkspace& ws,
                            Eigen::VectorXd* dz, Eigen::VectorXd* dv, Phases phases) {
  const int na = p.model->n_actuated;
  if (dz != nullptr) dz->setZero();
  if (dv != nullptr) dv->setZero();
  double squares = 0.0;
  if (covers(phases, Phases::kSupport)) {
    ws.torque_slope.head(na) = 2.0 * rho * ws.support.n;
    squares += ws.support.n.squaredNorm();
  }
  if (covers(phases, Phases::kFlight)) {
    ws.torque_slope.tail(na) = 2.0 * rho * ws.flight.n;
    squares += ws.flight.n.squaredNorm();
  }
  if (dz != nullptr || dv != nullptr) chainThroughTorques(p, ws, dz, dv, phases);
  return rho * squares;
}

}  // namespace gaitopt
