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

double runningCost(const GaitProblem& p, const CostOptions& cost,
                   const Eigen::Ref<const Eigen::VectorXd>& z,
                   const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::VectorXd* dz,
                   Eigen::VectorXd* dv) {
  if (cost.type == CostType::kNetWork) return netWorkIntegrand(p, z, v, dz, dv);
  const int na = p.model->n_actuated;
  const double alpha = z(p.alpha());
  const double weight[2] = {alpha * p.period, (1.0 - alpha) * p.period};
  const int rate_offset[2] = {p.xsd(), p.xfd()};
  if (dz != nullptr) dz->setZero();
  double phase_cost[2] = {0.0, 0.0};
  for (int phase = 0; phase < 2; ++phase) {
    for (int i = 0; i < na; ++i) {
      const double rate = z(rate_offset[phase] + i);
      const double torque = v(phase * na + i);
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
      if (dv != nullptr) (*dv)(phase * na + i) = weight[phase] * d_torque;
    }
  }
  if (dz != nullptr) (*dz)(p.alpha()) = p.period * (phase_cost[0] - phase_cost[1]);
  return weight[0] * phase_cost[0] + weight[1] * phase_cost[1];
}

}  // namespace gaitopt
