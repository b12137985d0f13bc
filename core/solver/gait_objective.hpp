// The gait problem as an Objective for the minimiser: the variables y = (z0' with the support
// ratio as a logit, the control nodes V column by column), the objective and gradient from the
// adjoint, and the metric of the function space (eq. 34's gradient in L2).
//
// alpha = 1 / (1 + exp(-a)) keeps the support ratio strictly inside (0, 1) for every a. The
// metric is Euclidean on z0' and the lumped (trapezoid) L2 mass of the hat functions on the
// controls divided by the square of an acceleration scale, so inner products, and with them
// the iterations, do not depend on M. The scale [rad/s^2] balances a unit of the controls (joint
// accelerations) against a unit of z0' (rad, m/s): by default 4 / T^2, the acceleration that
// moves a joint by about 1 rad over a support phase.
#pragma once

#include <Eigen/Core>

#include "core/solver/adjoint_gradient.hpp"
#include "core/solver/minimizer.hpp"

namespace gaitopt {

class GaitObjective : public Objective {
 public:
  // control_scale > 0 [rad/s^2]: the joint-acceleration scale of the metric.
  // hold_support_ratio: alpha stays at its value in the starting point (its derivatives are
  // reported as zero).
  GaitObjective(AdjointGradient& gradient, double control_scale, bool hold_support_ratio = false);

  // y from z0' (nz0, alpha in (0, 1)) and V (M x 2N), and back.
  Eigen::VectorXd pack(const Eigen::VectorXd& z0p, const Eigen::MatrixXd& V) const;
  void unpack(const Eigen::VectorXd& y, Eigen::VectorXd& z0p, Eigen::MatrixXd& V) const;
  // The diagonal metric of y (all entries > 0).
  Eigen::VectorXd metric() const;

  bool evaluate(const Eigen::VectorXd& y, double* f, Eigen::VectorXd* gradient) override;
  // evaluate() without the gradient, its forward solve at rtol = atol = `tolerance`
  // (AdjointGradient::evaluateAtTolerance).
  bool evaluateAtTolerance(const Eigen::VectorXd& y, double tolerance, double* f);
  // The take-off residual c (AdjointGradient::lastTakeoffResidual) and its Jacobian in y,
  // dc_dy (2 nq x size of y), the logit of alpha included; its costate solves at
  // `costate_tolerance` when positive (AdjointGradient::takeoffJacobian).
  AdjointStatus takeoffJacobian(const Eigen::VectorXd& y, Eigen::MatrixXd& dc_dy,
                                double costate_tolerance = 0.0);
  // evaluate() with the gradient and takeoffJacobian() at one point, from one forward and one
  // backward solve (AdjointGradient's combined evaluate).
  bool evaluateWithJacobian(const Eigen::VectorXd& y, double* f, Eigen::VectorXd& gradient,
                            Eigen::MatrixXd& dc_dy);

  AdjointGradient& adjoint() { return adjoint_; }
  // The pieces of the last successful evaluation, and the status of the last one.
  const ObjectiveValue& lastValue() const { return value_; }
  const AdjointStatus& lastStatus() const { return status_; }

 private:
  // d alpha / d logit, or 0 where alpha is held or clamped.
  double supportRatioDerivative(double logit, double alpha) const;
  // The y-gradient and y-Jacobian from the adjoint's z0' and V blocks (at y, z0p_ unpacked).
  void gradientInY(const Eigen::VectorXd& y, Eigen::VectorXd& gradient) const;
  void jacobianInY(const Eigen::VectorXd& y, Eigen::MatrixXd& dc_dy) const;

  AdjointGradient& adjoint_;
  const GaitProblem& p_;
  int M_;
  double control_scale_;  // [rad/s^2]
  bool hold_support_ratio_;
  Eigen::VectorXd z0p_, grad_z0p_;
  Eigen::MatrixXd V_, grad_V_, dc_dz0p_, dc_dV_;
  ObjectiveValue value_;
  AdjointStatus status_;
};

}  // namespace gaitopt
