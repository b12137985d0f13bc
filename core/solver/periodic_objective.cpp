#include "core/solver/periodic_objective.hpp"

#include <cmath>
#include <cstdio>

#include "core/solver/stopwatch.hpp"

namespace gaitopt {
namespace {

// J w^-1 and the factorised J w^-1 J^T of the metric projection at a point with Jacobian J.
void factorNormal(const Eigen::MatrixXd& J, const Eigen::VectorXd& w_inv, Eigen::MatrixXd& JWinv,
                  Eigen::LDLT<Eigen::MatrixXd>& normal) {
  JWinv = J * w_inv.asDiagonal();
  Eigen::MatrixXd JWJ = JWinv * J.transpose();
  // A whisker of Tikhonov keeps the factorisation defined if two rows of c become dependent.
  JWJ.diagonal().array() += 1e-14 * JWJ.diagonal().maxCoeff();
  normal.compute(JWJ);
}

// The Lagrangian's gradient on the tangent space: raw + J^T mu, mu minimising the metric norm
// of w^-1 (raw + J^T mu).
void projectGradient(const Eigen::VectorXd& raw, const Eigen::MatrixXd& J,
                     const Eigen::MatrixXd& JWinv, const Eigen::LDLT<Eigen::MatrixXd>& normal,
                     Eigen::VectorXd& multipliers, Eigen::VectorXd& gradient) {
  multipliers = -normal.solve(JWinv * raw);
  gradient = raw;
  gradient.noalias() += J.transpose() * multipliers;
}
}  // namespace

PeriodicObjective::PeriodicObjective(GaitObjective& objective,
                                     const PeriodicObjectiveOptions& options)
    : objective_(objective), options_(options), w_(objective.metric()), w_inv_(w_.cwiseInverse()) {}

AdjointStatus PeriodicObjective::linearise(const Eigen::VectorXd& y,
                                           const Eigen::MatrixXd* jacobian) {
  if (jacobian != nullptr && jacobian->cols() == y.size()) {
    J_ = *jacobian;
  } else {
    const Stopwatch watch;
    status_ = objective_.takeoffJacobian(y, J_);
    ++stats_.jacobian_evaluations;
    stats_.jacobian_seconds += watch.seconds();
    if (!status_.ok) return status_;
  }
  factorNormal(J_, w_inv_, JWinv_, normal_);
  linearised_ = true;
  status_ = {};
  return status_;
}

bool PeriodicObjective::restore(Eigen::VectorXd& z, double* f) {
  AdjointGradient& adjoint = objective_.adjoint();
  // Corrections dz = -w^-1 B^T (B w^-1 B^T)^-1 c, B starting at J of the linearisation point
  // and improved by Broyden's update after each step (in the metric), so that they converge
  // superlinearly near the point. Far from it (the manifold curves: a tangent step of 0.03 in
  // the metric can leave ||c|| ~ 1) a correction that does not contract is undone and B is
  // replaced by the Jacobian solved there (its costates at coarse_jacobian_tolerance while
  // ||c|| > coarse_residual), at most max_jacobian_refreshes times.
  B_ = J_;
  BWinv_ = JWinv_;
  normalB_ = normal_;
  double previous = INFINITY;
  int refreshes = 0;
  bool refreshed = false;  // c_prev_ and B are fresh at z: no Broyden update
  double best = INFINITY, best_f = 0.0;
  // Stalled corrections: the best point if it is within acceptable_residual, else undefined.
  auto settle = [&] {
    if (!(best <= options_.acceptable_residual)) return false;
    z = best_z_;
    *f = best_f;
    last_residual_ = best;
    status_ = {};  // a later correction's failure does not concern the point kept
    return true;
  };
  bool coarse =
      options_.coarse_tolerance > 0.0 && !(last_initial_residual_ <= options_.coarse_residual);
  for (int k = 0;; ++k) {
    const bool ok = coarse ? objective_.evaluateAtTolerance(z, options_.coarse_tolerance, f)
                           : objective_.evaluate(z, f, nullptr);
    const bool exact = !coarse;  // c and f at the objective's own accuracy
    ++stats_.residual_evaluations;
    stats_.forward_seconds += adjoint.stats().forward_seconds;
    status_ = objective_.lastStatus();
    if (status_.cancelled) return false;
    const double norm = ok ? adjoint.lastTakeoffResidual().norm() : INFINITY;
    if (k == 0) last_initial_residual_ = norm;
    if (coarse && norm <= options_.coarse_residual) coarse = false;  // the rest at full accuracy
    if (exact && norm <= options_.tolerance) {
      last_residual_ = norm;
      return true;
    }
    if (k == 0 && !(norm <= options_.max_initial_residual)) return false;
    if (exact && norm < best) {
      best = norm, best_f = *f;
      best_z_ = z;
    }
    const bool contracted = norm <= options_.min_contraction * previous;
    if (k > 0 && contracted && !refreshed) {
      // B <- B + (c - c_prev - B dz) (w dz)^T / (dz^T w dz)
      const Eigen::VectorXd& c = adjoint.lastTakeoffResidual();
      const Eigen::VectorXd wdz = w_.cwiseProduct(step_);
      B_.noalias() += (c - c_prev_ - B_ * step_) * (wdz.transpose() / step_.dot(wdz));
      BWinv_ = B_ * w_inv_.asDiagonal();
      normalB_.compute(BWinv_ * B_.transpose());
    }
    refreshed = false;
    if (k >= options_.max_corrections) return settle();
    if (!contracted) {
      if (k == 0 || refreshes >= options_.max_jacobian_refreshes) return settle();
      z -= step_;  // back to the best point, with a Jacobian solved there
      const Stopwatch watch;
      const AdjointStatus status = objective_.takeoffJacobian(
          z, B_, previous > options_.coarse_residual ? options_.coarse_jacobian_tolerance : 0.0);
      ++stats_.jacobian_evaluations;
      stats_.jacobian_seconds += watch.seconds();
      status_ = status;
      if (!status.ok) return false;
      ++refreshes;
      refreshed = true;
      BWinv_ = B_ * w_inv_.asDiagonal();
      normalB_.compute(BWinv_ * B_.transpose());
    } else {
      previous = norm;
    }
    c_prev_ = adjoint.lastTakeoffResidual();
    step_.noalias() = -BWinv_.transpose() * normalB_.solve(c_prev_);
    z += step_;
  }
}

void PeriodicObjective::project(const Eigen::VectorXd& raw_gradient, Eigen::VectorXd& gradient) {
  projectGradient(raw_gradient, J_, JWinv_, normal_, multipliers_, gradient);
}

void PeriodicObjective::projectAtTrialPoint(Eigen::VectorXd& gradient) {
  factorNormal(last_J_, w_inv_, trial_JWinv_, trial_normal_);
  projectGradient(last_raw_gradient_, last_J_, trial_JWinv_, trial_normal_, multipliers_, gradient);
}

void PeriodicObjective::tangent(Eigen::VectorXd& dx) {
  if (!linearised_) return;
  dx.noalias() -= JWinv_.transpose() * normal_.solve(J_ * dx);
}

bool PeriodicObjective::evaluate(const Eigen::VectorXd& x, double* f, Eigen::VectorXd* gradient) {
  if (!linearised_ && !linearise(x).ok) return false;
  ++stats_.evaluations;
  last_x_ = x;
  last_z_ = x;
  last_has_gradient_ = false;
  if (!restore(last_z_, &last_f_)) {
    ++stats_.failed_restorations;
    last_x_.resize(0);
    return false;
  }
  *f = last_f_;
  if (gradient == nullptr) return true;
  // The gradient and the Jacobian at the restored point itself: its projection there is the
  // slope of the restored objective along the line search's direction (to first order in the
  // restoration's step), and the Jacobian is the next linearisation if the point is accepted.
  // Projected at the linearisation point instead, the normal components left by the change
  // of J made slopes more than 60 times the initial one where f fell steadily, and the line
  // search spent 5-6 trial points per iteration.
  const bool ok = objective_.evaluateWithJacobian(last_z_, &last_f_, last_raw_gradient_, last_J_);
  ++stats_.gradient_evaluations;
  stats_.forward_seconds += objective_.adjoint().stats().forward_seconds;
  stats_.adjoint_seconds += objective_.adjoint().stats().backward_seconds;
  status_ = objective_.lastStatus();
  if (!ok) {
    last_x_.resize(0);
    return false;
  }
  last_has_gradient_ = true;
  last_value_ = objective_.lastValue();
  // Kept: the line search may come back to this (defined) point after undefined trials.
  kept_x_ = last_x_, kept_z_ = last_z_, kept_f_ = last_f_;
  kept_raw_gradient_ = last_raw_gradient_, kept_residual_ = last_residual_;
  kept_value_ = last_value_, kept_J_ = last_J_;
  *f = last_f_;
  projectAtTrialPoint(*gradient);
  return true;
}

bool PeriodicObjective::retract(Eigen::VectorXd& x, double* f, Eigen::VectorXd* gradient) {
  const bool is_last = last_x_.size() == x.size() && last_x_ == x && last_has_gradient_;
  if (!is_last && kept_x_.size() == x.size() && kept_x_ == x) {
    // The line search settled on an earlier trial point: take its restoration back.
    last_x_ = kept_x_, last_z_ = kept_z_, last_f_ = kept_f_;
    last_raw_gradient_ = kept_raw_gradient_, last_residual_ = kept_residual_;
    last_value_ = kept_value_, last_J_ = kept_J_;
  } else if (!is_last && !evaluate(x, f, gradient)) {
    return false;
  }
  kept_x_.resize(0);
  x = last_z_;
  *f = last_f_;
  accepted_value_ = last_value_;
  accepted_residual_ = last_residual_;
  if (!linearise(x, &last_J_).ok) return false;
  if (gradient != nullptr) project(last_raw_gradient_, *gradient);
  return true;
}

}  // namespace gaitopt
