// Set-up of the adjoint gradient and its public calls; the solves themselves are in
// adjoint_forward.cpp and adjoint_backward.cpp, CVODES's callbacks in adjoint_callbacks.cpp.
#include "core/solver/adjoint_gradient.hpp"

#include <stdexcept>

#include "core/problem/control_nodes.hpp"
#include "core/solver/adjoint_gradient_impl.hpp"

namespace gaitopt {

AdjointGradient::Impl::Impl(const GaitProblem& problem, int nodes, const AdjointOptions& options)
    : p(problem),
      ws(p),
      opt(options),
      physical(p, options.physical),
      M(nodes),
      nz(p.nz),
      nv(p.nv()),
      nc(2 * p.nq),
      n_integrals(physical.active() ? 4 : 3),
      ncol(1 + nc),
      V(Eigen::MatrixXd::Zero(nodes, p.nv())),
      v(Eigen::VectorXd::Zero(p.nv())),
      gv(Eigen::VectorXd::Zero(p.nv())),
      f_scratch(Eigen::VectorXd::Zero(p.nz)),
      A(Eigen::MatrixXd::Zero(p.nz, p.nz)),
      B(Eigen::MatrixXd::Zero(p.nz, p.nv())),
      df0dz(Eigen::VectorXd::Zero(p.nz)),
      df0dv(Eigen::VectorXd::Zero(p.nv())),
      dPdz(Eigen::VectorXd::Zero(p.nz)),
      dPdv(Eigen::VectorXd::Zero(p.nv())),
      cache_z(Eigen::VectorXd::Zero(p.nz)),
      z0(Eigen::VectorXd::Zero(p.nz)),
      z1(Eigen::VectorXd::Zero(p.nz)),
      D(Eigen::MatrixXd::Zero(p.nz, p.nz0())),
      c(Eigen::VectorXd::Zero(2 * p.nq)),
      dc(Eigen::MatrixXd::Zero(2 * p.nq, p.nz)),
      node_moments(Eigen::MatrixXd::Zero(2 * p.nv() * ncol, nodes)),
      scratch_V(Eigen::MatrixXd::Zero(nodes, p.nv())),
      ctx(sundials::makeContext()),
      y(sundials::makeVector(nz + n_integrals, ctx.get())),
      yB(sundials::makeVector(static_cast<long>(nz) * ncol, ctx.get())),
      qB(sundials::makeVector(2L * nv * ncol, ctx.get())),
      nls(sundials::makeFixedPointSolver(y.get(), ctx.get())),
      nlsB(sundials::makeFixedPointSolver(yB.get(), ctx.get())),
      mem(sundials::makeStateCvode(ctx.get())) {}

AdjointStatus AdjointGradient::Impl::failure(const std::string& what, int flag) const {
  AdjointStatus status;
  status.ok = false;
  status.cancelled = cancelled;
  status.message = cancelled ? "cancelled" : what;
  if (cancelled) return status;
  if (flag != 0) status.message += ": " + sundials::flagName(flag);
  if (dynamics_failed) status.message += " (" + dynamics_message + ")";
  if (!cvodes_message.empty()) status.message += " [" + cvodes_message + "]";
  return status;
}

AdjointGradient::AdjointGradient(const GaitProblem& problem, int nodes,
                                 const AdjointOptions& options) {
  if (nodes < 2) throw std::invalid_argument("AdjointGradient: at least 2 control nodes");
  if (!(options.rtol > 0.0) || !(options.atol > 0.0) || !(options.rtol_adjoint > 0.0) ||
      !(options.atol_adjoint > 0.0))
    throw std::invalid_argument("AdjointGradient: tolerances must be positive");
  if (!(options.jacobian_tolerance > 0.0))
    throw std::invalid_argument("AdjointGradient: tolerances must be positive");
  if (options.max_steps <= 0 || options.checkpoint_steps <= 0)
    throw std::invalid_argument("AdjointGradient: step limits must be positive");
  if (!(options.penalty_weight >= 0.0) || !(options.torque_weight >= 0.0))
    throw std::invalid_argument("AdjointGradient: weights must be non-negative");
  impl_ = std::make_unique<Impl>(problem, nodes, options);
}

AdjointGradient::~AdjointGradient() = default;

int AdjointGradient::nodes() const { return impl_->M; }
const GaitProblem& AdjointGradient::problem() const { return impl_->p; }
const AdjointOptions& AdjointGradient::options() const { return impl_->opt; }
const AdjointStats& AdjointGradient::stats() const { return impl_->stats; }

const Eigen::VectorXd& AdjointGradient::lastTakeoffResidual() const { return impl_->c; }
const Eigen::VectorXd& AdjointGradient::finalState() const { return impl_->z1; }

AdjointStatus AdjointGradient::evaluate(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                                        const Eigen::Ref<const Eigen::MatrixXd>& V,
                                        ObjectiveValue& value) {
  return impl_->forward(z0p, V, value, false, impl_->opt.rtol, impl_->opt.atol);
}

AdjointStatus AdjointGradient::evaluateAtTolerance(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                                                   const Eigen::Ref<const Eigen::MatrixXd>& V,
                                                   double tolerance, ObjectiveValue& value) {
  if (!(tolerance > 0.0)) return {false, false, "the tolerance must be positive"};
  return impl_->forward(z0p, V, value, false, tolerance, tolerance);
}

AdjointStatus AdjointGradient::evaluate(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                                        const Eigen::Ref<const Eigen::MatrixXd>& V,
                                        ObjectiveValue& value, Eigen::VectorXd& grad_z0p,
                                        Eigen::MatrixXd& grad_V) {
  Impl& m = *impl_;
  AdjointStatus status = m.forward(z0p, V, value, true, m.opt.rtol, m.opt.atol);
  if (!status.ok) return status;
  status = m.backward(0, 1, m.opt.rtol_adjoint);
  if (!status.ok) return status;
  return m.gradientFromColumn0(grad_z0p, grad_V);
}

AdjointStatus AdjointGradient::evaluate(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                                        const Eigen::Ref<const Eigen::MatrixXd>& V,
                                        ObjectiveValue& value, Eigen::VectorXd& grad_z0p,
                                        Eigen::MatrixXd& grad_V, Eigen::MatrixXd& dc_dz0p,
                                        Eigen::MatrixXd& dc_dV) {
  Impl& m = *impl_;
  AdjointStatus status = m.forward(z0p, V, value, true, m.opt.rtol, m.opt.atol);
  if (!status.ok) return status;
  status = m.backward(0, m.ncol, m.opt.rtol_adjoint);
  if (!status.ok) return status;
  status = m.gradientFromColumn0(grad_z0p, grad_V);
  if (!status.ok) return status;
  return m.jacobianFromColumns(dc_dz0p, dc_dV);
}

AdjointStatus AdjointGradient::takeoffJacobian(const Eigen::Ref<const Eigen::VectorXd>& z0p,
                                               const Eigen::Ref<const Eigen::MatrixXd>& V,
                                               ObjectiveValue& value, Eigen::MatrixXd& dc_dz0p,
                                               Eigen::MatrixXd& dc_dV) {
  Impl& m = *impl_;
  AdjointStatus status = m.forward(z0p, V, value, true, m.opt.rtol, m.opt.atol);
  if (!status.ok) return status;
  status = m.backward(1, m.nc, m.opt.jacobian_tolerance);
  if (!status.ok) return status;
  return m.jacobianFromColumns(dc_dz0p, dc_dV);
}

}  // namespace gaitopt
