#include "core/problem/physical_penalty.hpp"

#include <algorithm>
#include <cmath>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/support_dynamics.hpp"
#include "core/problem/bolza_dynamics.hpp"

namespace gaitopt {

void validatePhysicalConstraints(const PhysicalConstraints& c, const Model& model) {
  using F = ProblemField;
  // The upper bounds are the plausible ranges (api/openapi.yaml).
  if (!(c.friction_coefficient > 0.0 && c.friction_coefficient <= 10.0))
    throw ProblemError(F::kFrictionCoefficient, "must be in (0, 10]");
  if (!(c.weight > 0.0 && c.weight <= 1e12))
    throw ProblemError(F::kConstraintWeight, "must be in (0, 1e12]");
  if (!(c.margin >= 0.0 && c.margin < 1.0))
    throw ProblemError(F::kConstraintMargin, "must be in [0, 1)");
  auto anyLimit = [&](double JointLimits::*field) {
    for (const Body& b : model.bodies) {
      if (b.actuated && b.limits.*field > 0.0) return true;
    }
    return false;
  };
  if (c.torque_limits && !anyLimit(&JointLimits::effort))
    throw ProblemError(F::kTorqueLimits, "no actuated joint of the URDF gives an effort limit");
  if (c.velocity_limits && !anyLimit(&JointLimits::velocity))
    throw ProblemError(F::kVelocityLimits, "no actuated joint of the URDF gives a velocity limit");
  const bool any_range = std::any_of(model.bodies.begin(), model.bodies.end(), [](const Body& b) {
    return b.actuated && b.limits.has_position_limits && b.limits.upper > b.limits.lower;
  });
  if (c.joint_limits && !any_range)
    throw ProblemError(F::kJointLimits, "no actuated joint of the URDF gives position limits");
}

PhysicalPenalty::PhysicalPenalty(const GaitProblem& problem, const PhysicalConstraints& constraints)
    : problem_(problem),
      constraints_(constraints),
      q_(Eigen::VectorXd::Zero(problem.nq)),
      qd_(Eigen::VectorXd::Zero(problem.nq)),
      stance_jc_(Eigen::MatrixXd::Zero(problem.model->contact_dim(), problem.nq)),
      height_dxs_(Eigen::RowVectorXd::Zero(problem.ns)) {
  const Model& model = *problem.model;
  const double weight_N = model.total_mass * model.gravity_W.norm();
  force_scale_ = weight_N > 0.0 ? weight_N : 1.0;
  // The leg length: the stance foot's depth below the base at zero coordinates.
  Workspace ws(model);
  forwardKinematics(model, ws, Eigen::VectorXd::Zero(model.nq));
  const double leg = std::abs(contactPosition(model, ws.tree, problem.stance).z());
  height_scale_ = leg >= 1e-3 ? leg : 1.0;
  for (int r = 0; r < model.contact_dim(); ++r) {
    if (model.contactAxis(r) == 2)
      normal_row_ = r;
    else
      tangent_rows_.push_back(r);
  }
  for (int i = 0; i < model.n_actuated; ++i) {
    const JointLimits& limits = model.bodies[model.body_of_coordinate[i]].limits;
    if (limits.effort > 0.0) efforts_.push_back({i, limits.effort});
    if (limits.velocity > 0.0) velocities_.push_back({i, limits.velocity});
    if (limits.has_position_limits && limits.upper > limits.lower)
      ranges_.push_back({i, limits.lower, limits.upper});
  }
}

bool PhysicalPenalty::integrand(ProblemWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& z,
                                double& value, Eigen::VectorXd* dz, Eigen::VectorXd* dv,
                                Phases phases) {
  const GaitProblem& p = problem_;
  const Model& model = *p.model;
  const PhysicalConstraints& c = constraints_;
  const int na = model.n_actuated;
  const int ns = p.ns;
  const int nq = p.nq;
  value = 0.0;
  if (dz != nullptr) dz->setZero();
  if (dv != nullptr) dv->setZero();
  if (!c.any()) return true;
  const double alpha = z(p.alpha());
  const double duration[2] = {alpha * p.period, (1.0 - alpha) * p.period};  // support, flight
  double squares[2] = {0.0, 0.0};  // sum_k max(0, g_k)^2 per phase
  // Adds max(0, g)^2 to the phase's sum; returns the factor of dg in the integrand's
  // differential (0 when the condition holds).
  auto term = [&](int phase, double g, bool tightened = true) {
    if (tightened) g += c.margin;
    if (!(g > 0.0)) return 0.0;
    squares[phase] += g * g;
    return 2.0 * g * c.weight * duration[phase];
  };
  // Bounds on the rates theta_d (both phases) and the torques n (both phases): two one-sided
  // terms per limited joint; the torques' gradient goes through the hybrid dynamics.
  const int rate_offset[2] = {p.xsd(), p.xfd()};
  const Eigen::VectorXd* torques[2] = {&ws.support.n, &ws.flight.n};
  const bool support = covers(phases, Phases::kSupport);
  const bool flight = covers(phases, Phases::kFlight);
  ws.torque_slope.setZero();
  for (int phase = 0; phase < 2; ++phase) {
    if (!(phase == 0 ? support : flight)) continue;
    if (c.velocity_limits) {
      for (const Limit& limit : velocities_) {
        const int index = rate_offset[phase] + limit.joint;
        for (const double sign : {1.0, -1.0}) {
          const double factor = term(phase, sign * z(index) / limit.bound - 1.0);
          if (factor != 0.0 && dz != nullptr) (*dz)(index) += factor * sign / limit.bound;
        }
      }
    }
    if (c.torque_limits) {
      for (const Limit& limit : efforts_) {
        const double torque = (*torques[phase])(limit.joint);
        for (const double sign : {1.0, -1.0}) {
          const double factor = term(phase, sign * torque / limit.bound - 1.0);
          ws.torque_slope(phase * na + limit.joint) += factor * sign / limit.bound;
        }
      }
    }
    if (c.joint_limits) {
      const int offset = phase == 0 ? p.xs() : p.xf();
      for (const Range& range : ranges_) {
        const int index = offset + range.joint;
        const double r = range.upper - range.lower;
        const double upper = term(phase, (z(index) - range.upper) / r);
        const double lower = term(phase, (range.lower - z(index)) / r);
        if (dz != nullptr) (*dz)(index) += (upper - lower) / r;
      }
    }
  }

  if (dz != nullptr || dv != nullptr) chainThroughTorques(p, ws, dz, dv, phases);

  // Support: the ground force on the stance foot.
  if (support && (c.normal_force || c.friction)) {
    const SupportHybrid& s = ws.support;
    const int rz = normal_row_;
    const double F = force_scale_;
    // dg = (a dfz + b dft) / F for the violation g = (a fz + b ft) / F of rows rz and rt.
    auto addForce = [&](double factor, double a, int rt, double b) {
      if (factor == 0.0) return;
      const double ka = factor * a / F;
      const double kb = factor * b / F;
      if (dz != nullptr) {
        dz->segment(p.xs(), ns) += ka * s.dgrf_dxs.row(rz).transpose();
        dz->segment(p.xsd(), ns) += ka * s.dgrf_dxsd.row(rz).transpose();
        if (b != 0.0) {
          dz->segment(p.xs(), ns) += kb * s.dgrf_dxs.row(rt).transpose();
          dz->segment(p.xsd(), ns) += kb * s.dgrf_dxsd.row(rt).transpose();
        }
      }
      if (dv != nullptr) {
        dv->head(na) += ka * s.dgrf_du.row(rz).transpose();
        if (b != 0.0) dv->head(na) += kb * s.dgrf_du.row(rt).transpose();
      }
    };
    const double fz = s.grf(rz);
    if (c.normal_force) addForce(term(0, -fz / F), -1.0, rz, 0.0);
    const double mu = c.friction_coefficient;
    if (c.friction && tangent_rows_.size() == 1) {
      const int rt = tangent_rows_[0];
      for (const double sign : {1.0, -1.0})
        addForce(term(0, (sign * s.grf(rt) - mu * fz) / F), -mu, rt, sign);
    } else if (c.friction) {
      // The circular cone, smoothed at f_t = 0: its gradient there is that of -mu fz.
      const int rx = tangent_rows_[0], ry = tangent_rows_[1];
      const double d = 1e-3 * F;
      const double ft = std::sqrt(s.grf(rx) * s.grf(rx) + s.grf(ry) * s.grf(ry) + d * d);
      const double factor = term(0, (ft - mu * fz) / F);
      addForce(factor, -mu, rx, s.grf(rx) / ft);
      addForce(factor, 0.0, ry, s.grf(ry) / ft);
    }
  }

  // Foot heights: the landing (swing) foot in support, both feet in flight.
  if (support && c.foot_clearance) {
    const int rz = normal_row_;
    const double l = height_scale_;
    // Support: the full configuration (x_s, p = -h(x_s)). The landing foot's height varies with
    // x_s directly and through p: d z / d x_s = Jc_L(z, x_s) - Jc_L(z, p) Jc_S(:, x_s).
    q_.head(ns) = z.segment(p.xs(), ns);
    qd_.head(ns) = z.segment(p.xsd(), ns);
    completeSupportState<double>(model, ws.dynamics.tree, p.stance, q_, qd_);
    const double height = contactPosition(model, ws.dynamics.tree, p.landing).z();
    const double factor = term(0, -height / l);
    if (factor != 0.0 && dz != nullptr) {
      stance_jc_ = contactJacobian(model, ws.dynamics, p.stance);
      const Eigen::MatrixXd& Jc = contactJacobian(model, ws.dynamics, p.landing);
      height_dxs_ = Jc.row(rz).head(ns);
      height_dxs_.noalias() -= Jc.row(rz).tail(nq - ns) * stance_jc_.leftCols(ns);
      dz->segment(p.xs(), ns) -= (factor / l) * height_dxs_.transpose();
    }
  }
  if (flight && c.foot_clearance) {
    const int rz = normal_row_;
    const double l = height_scale_;
    // Flight: the flight coordinates are the full configuration.
    forwardKinematics(model, ws.dynamics, z.segment(p.xf(), nq));
    for (const int foot : {p.stance, p.landing}) {
      const double foot_height = contactPosition(model, ws.dynamics.tree, foot).z();
      const double foot_factor = term(1, -foot_height / l, false);
      if (foot_factor != 0.0 && dz != nullptr) {
        dz->segment(p.xf(), nq) -=
            (foot_factor / l) * contactJacobian(model, ws.dynamics, foot).row(rz).transpose();
      }
    }
  }

  value = c.weight * (duration[0] * squares[0] + duration[1] * squares[1]);
  if (dz != nullptr) (*dz)(p.alpha()) += c.weight * p.period * (squares[0] - squares[1]);
  return std::isfinite(value);
}

}  // namespace gaitopt
