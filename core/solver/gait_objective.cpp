#include "core/solver/gait_objective.hpp"

#include <algorithm>
#include <cmath>

namespace gaitopt {
namespace {
// Beyond |a| = 30 the logistic rounds to 0 or 1 in double precision; alpha stays strictly
// inside (0, 1) (within 1e-13 of the ends) by holding a there.
constexpr double kMaxLogit = 30.0;
}  // namespace

GaitObjective::GaitObjective(AdjointGradient& gradient, double control_scale,
                             bool hold_support_ratio)
    : adjoint_(gradient),
      p_(gradient.problem()),
      M_(gradient.nodes()),
      control_scale_(control_scale),
      hold_support_ratio_(hold_support_ratio),
      z0p_(Eigen::VectorXd::Zero(p_.nz0())),
      grad_z0p_(Eigen::VectorXd::Zero(p_.nz0())),
      V_(Eigen::MatrixXd::Zero(M_, p_.nv())),
      grad_V_(Eigen::MatrixXd::Zero(M_, p_.nv())) {}

Eigen::VectorXd GaitObjective::pack(const Eigen::VectorXd& z0p, const Eigen::MatrixXd& V) const {
  Eigen::VectorXd y(p_.nz0() + M_ * p_.nv());
  y.head(p_.nz0()) = z0p;
  const double alpha = z0p(p_.nz0() - 1);
  y(p_.nz0() - 1) = std::log(alpha / (1.0 - alpha));
  y.tail(M_ * p_.nv()) = Eigen::Map<const Eigen::VectorXd>(V.data(), V.size());
  return y;
}

void GaitObjective::unpack(const Eigen::VectorXd& y, Eigen::VectorXd& z0p,
                           Eigen::MatrixXd& V) const {
  z0p = y.head(p_.nz0());
  z0p(p_.nz0() - 1) = 1.0 / (1.0 + std::exp(-std::clamp(y(p_.nz0() - 1), -kMaxLogit, kMaxLogit)));
  V = Eigen::Map<const Eigen::MatrixXd>(y.data() + p_.nz0(), M_, p_.nv());
}

Eigen::VectorXd GaitObjective::metric() const {
  Eigen::VectorXd w = Eigen::VectorXd::Ones(p_.nz0() + M_ * p_.nv());
  const double h = 1.0 / ((M_ - 1) * control_scale_ * control_scale_);
  for (int j = 0; j < p_.nv(); ++j) {
    for (int k = 0; k < M_; ++k) {
      w(p_.nz0() + j * M_ + k) = (k == 0 || k == M_ - 1) ? 0.5 * h : h;
    }
  }
  return w;
}

double GaitObjective::supportRatioDerivative(double logit, double alpha) const {
  // Zero where alpha does not move: held, or clamped at the logit's bound. With that entry of
  // every gradient and Jacobian zero, the minimisers' steps and the restoration's corrections
  // leave the logit where it is.
  if (hold_support_ratio_ || std::abs(logit) > kMaxLogit) return 0.0;
  return alpha * (1.0 - alpha);  // d alpha / d a
}

void GaitObjective::jacobianInY(const Eigen::VectorXd& y, Eigen::MatrixXd& dc_dy) const {
  dc_dy.resize(dc_dz0p_.rows(), y.size());
  dc_dy.leftCols(p_.nz0()) = dc_dz0p_;
  dc_dy.col(p_.nz0() - 1) *= supportRatioDerivative(y(p_.nz0() - 1), z0p_(p_.nz0() - 1));
  dc_dy.rightCols(dc_dV_.cols()) = dc_dV_;
}

void GaitObjective::gradientInY(const Eigen::VectorXd& y, Eigen::VectorXd& gradient) const {
  gradient.resize(y.size());
  gradient.head(p_.nz0()) = grad_z0p_;
  gradient(p_.nz0() - 1) *= supportRatioDerivative(y(p_.nz0() - 1), z0p_(p_.nz0() - 1));
  gradient.tail(M_ * p_.nv()) = Eigen::Map<const Eigen::VectorXd>(grad_V_.data(), grad_V_.size());
}

AdjointStatus GaitObjective::takeoffJacobian(const Eigen::VectorXd& y, Eigen::MatrixXd& dc_dy,
                                             double costate_tolerance) {
  unpack(y, z0p_, V_);
  ObjectiveValue value;
  const AdjointStatus status =
      adjoint_.takeoffJacobian(z0p_, V_, value, dc_dz0p_, dc_dV_, costate_tolerance);
  if (status.ok) jacobianInY(y, dc_dy);
  return status;
}

bool GaitObjective::evaluate(const Eigen::VectorXd& y, double* f, Eigen::VectorXd* gradient) {
  unpack(y, z0p_, V_);
  ObjectiveValue value;
  status_ = gradient != nullptr ? adjoint_.evaluate(z0p_, V_, value, grad_z0p_, grad_V_)
                                : adjoint_.evaluate(z0p_, V_, value);
  if (!status_.ok) return false;
  value_ = value;
  *f = value.objective;
  if (gradient != nullptr) gradientInY(y, *gradient);
  return true;
}

bool GaitObjective::evaluateAtTolerance(const Eigen::VectorXd& y, double tolerance, double* f) {
  unpack(y, z0p_, V_);
  ObjectiveValue value;
  status_ = adjoint_.evaluateAtTolerance(z0p_, V_, tolerance, value);
  if (!status_.ok) return false;
  value_ = value;
  *f = value.objective;
  return true;
}

bool GaitObjective::evaluateWithJacobian(const Eigen::VectorXd& y, double* f,
                                         Eigen::VectorXd& gradient, Eigen::MatrixXd& dc_dy) {
  unpack(y, z0p_, V_);
  ObjectiveValue value;
  status_ = adjoint_.evaluate(z0p_, V_, value, grad_z0p_, grad_V_, dc_dz0p_, dc_dV_);
  if (!status_.ok) return false;
  value_ = value;
  *f = value.objective;
  gradientInY(y, gradient);
  jacobianInY(y, dc_dy);
  return true;
}

}  // namespace gaitopt
