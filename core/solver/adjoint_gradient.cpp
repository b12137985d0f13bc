// Set-up of the adjoint gradient and its public calls; the solves themselves are in
// adjoint_forward.cpp and adjoint_backward.cpp, CVODES's callbacks in adjoint_callbacks.cpp.
#include "core/solver/adjoint_gradient.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include "core/problem/control_nodes.hpp"
#include "core/solver/adjoint_gradient_impl.hpp"

namespace gaitopt {

PhaseIntegration::PhaseIntegration(const GaitProblem& problem, Phases which_phase, int nodes,
                                   int first, int last, const AdjointOptions& options,
                                   int integral_count, int columns, long max_stored)
    : p(problem),
      phase(which_phase),
      name(which_phase == Phases::kSupport ? "support phase: " : "flight phase: "),
      ws(p),
      opt(options),
      physical(p, options.physical),
      M(nodes),
      nz(p.nz),
      nv(p.nv()),
      n_integrals(integral_count),
      ncol(columns),
      row0(which_phase == Phases::kSupport ? p.xs() : p.xf()),
      rows(which_phase == Phases::kSupport ? 2 * p.ns : 2 * p.nq),
      control0(which_phase == Phases::kSupport ? 0 : p.model->n_actuated),
      na(p.model->n_actuated),
      alpha_row(p.alpha()),
      first_node(first),
      last_node(last),
      reversed(last < first),
      max_stored_steps(max_stored),
      z_full(Eigen::VectorXd::Zero(p.nz)),
      f_full(Eigen::VectorXd::Zero(p.nz)),
      v(Eigen::VectorXd::Zero(p.nv())),
      gv(Eigen::VectorXd::Zero(p.model->n_actuated)),
      A(Eigen::MatrixXd::Zero(p.nz, p.nz)),
      B(Eigen::MatrixXd::Zero(p.nz, p.nv())),
      df0dz(Eigen::VectorXd::Zero(p.nz)),
      df0dv(Eigen::VectorXd::Zero(p.nv())),
      dPdz(Eigen::VectorXd::Zero(p.nz)),
      dPdv(Eigen::VectorXd::Zero(p.nv())),
      cache_z(Eigen::VectorXd::Zero(p.nz)),
      y_start(Eigen::VectorXd::Zero(rows + 1 + n_integrals)),
      z1(Eigen::VectorXd::Zero(p.nz)),
      node_moments(Eigen::MatrixXd::Zero(2 * na * columns, nodes)),
      ctx(sundials::makeContext()),
      y(sundials::makeVector(rows + 1 + n_integrals, ctx.get())),
      yB(sundials::makeVector(static_cast<long>(rows + 1) * ncol, ctx.get())),
      qB(sundials::makeVector(2L * na * ncol, ctx.get())) {
  const int span = last_node - first_node;  // negative when reversed
  const int count = std::min(std::abs(span), kMaxIntervals);
  intervals.reserve(count);
  for (int j = 0; j < count; ++j) {
    Interval& interval = intervals.emplace_back();
    interval.first_node = first_node + j * span / count;
    interval.last_node = first_node + (j + 1) * span / count;
    interval.nls = sundials::makeFixedPointSolver(y.get(), ctx.get());
    interval.nlsB = sundials::makeFixedPointSolver(yB.get(), ctx.get());
    interval.mem = sundials::makeStateCvode(ctx.get());
  }
}

AdjointStatus PhaseIntegration::failure(const std::string& what, int flag) const {
  AdjointStatus result;
  result.ok = false;
  result.cancelled = cancelled;
  if (cancelled) {
    result.message = "cancelled";
    return result;
  }
  result.message = name + what;
  if (flag != 0) result.message += ": " + sundials::flagName(flag);
  if (dynamics_failed) result.message += " (" + dynamics_message + ")";
  if (!cvodes_message.empty()) result.message += " [" + cvodes_message + "]";
  return result;
}

namespace {

// The node tau_m where the support phase's two parts meet: about two thirds in, where the part
// on [0, tau_m] (on one thread) takes about as long as the flight phase with the other part (on
// the other; docs/solver.md). At M = 2, or one-sided, the second part is empty.
int meetingNode(int nodes, bool two_sided) {
  return two_sided ? (2 * (nodes - 1) + 1) / 3 : nodes - 1;
}

// A support part's share of the phase's store bound.
long storeShare(const AdjointOptions& options, int span, int nodes) {
  return std::max(1L, options.max_stored_steps * span / (nodes - 1));
}

}  // namespace

AdjointGradient::Impl::Impl(const GaitProblem& problem, int nodes, const AdjointOptions& options)
    : p(problem),
      ws(p),
      opt(options),
      M(nodes),
      nz(p.nz),
      nv(p.nv()),
      nc(2 * p.nq),
      n_integrals(options.physical.any() ? 4 : 3),
      ncol(1 + nc),
      meeting_node(meetingNode(nodes, options.two_sided_support)),
      support_early(p, Phases::kSupport, nodes, 0, meeting_node, opt, n_integrals, ncol,
                    storeShare(opt, meeting_node, nodes)),
      support_late(p, Phases::kSupport, nodes, nodes - 1, meeting_node, opt, n_integrals, ncol,
                   storeShare(opt, nodes - 1 - meeting_node, nodes)),
      flight(p, Phases::kFlight, nodes, 0, nodes - 1, opt, n_integrals, ncol, opt.max_stored_steps),
      integrations{&support_early, &support_late, &flight},
      V(Eigen::MatrixXd::Zero(nodes, p.nv())),
      z0(Eigen::VectorXd::Zero(p.nz)),
      z1(Eigen::VectorXd::Zero(p.nz)),
      last_z0p(Eigen::VectorXd::Zero(p.nz0())),
      D(Eigen::MatrixXd::Zero(p.nz, p.nz0())),
      c(Eigen::VectorXd::Zero(2 * p.nq)),
      dc(Eigen::MatrixXd::Zero(2 * p.nq, p.nz)),
      dphi_dc(Eigen::MatrixXd::Zero(2 * p.nq, ncol)),
      dphi_base(Eigen::MatrixXd::Zero(2 * p.nq, ncol)),
      lambda0(Eigen::MatrixXd::Zero(p.nz, ncol)),
      node_moments(Eigen::MatrixXd::Zero(2 * p.nv() * ncol, nodes)),
      late_start(Eigen::VectorXd::Zero(p.nz)),
      terminal_early(Eigen::MatrixXd::Zero(2 * p.ns + 1, ncol)),
      terminal_late(Eigen::MatrixXd::Zero(2 * p.ns + 1, ncol)),
      terminal_flight(Eigen::MatrixXd::Zero(2 * p.nq + 1, ncol)),
      scratch_V(Eigen::MatrixXd::Zero(nodes, p.nv())) {}

AdjointStatus AdjointGradient::Impl::failure(const std::string& what, int flag) const {
  AdjointStatus status;
  status.ok = false;
  status.message = what;
  if (flag != 0) status.message += ": " + sundials::flagName(flag);
  return status;
}

void AdjointGradient::Impl::run(int phase) {
  const int first = pending_first, count = pending_count;
  const double tolerance = pending_tolerance;
  if (phase == 0) {
    support_early.status = pending_forward
                               ? support_early.forward(z0, V, pending_rtol, pending_atol)
                               : support_early.backward(terminal_early, first, count, tolerance);
    return;
  }
  if (pending_forward) {
    flight.status = flight.forward(z0, V, pending_rtol, pending_atol);
    support_late.status = {};
    support_late.stats = AdjointStats{};
    if (!flight.status.ok) return;
    // The support phase's second part starts at take-off from the flight phase's end.
    late_start = flight.z1;
    late_start.segment(p.xs(), p.ns) = flight.z1.segment(p.xf(), p.ns);
    late_start.segment(p.xsd(), p.ns) = flight.z1.segment(p.xfd(), p.ns);
    support_late.status = support_late.forward(late_start, V, pending_rtol, pending_atol);
    return;
  }
  // Its costate at take-off is the flight phase's end's share through those coordinates.
  support_late.status = support_late.backward(terminal_late, first, count, tolerance);
  flight.status = {};
  if (!support_late.status.ok) return;
  const int ns = p.ns, nq = p.nq;
  const auto at_takeoff = support_late.costate();
  terminal_flight.topRows(ns) += at_takeoff.topRows(ns);
  terminal_flight.middleRows(nq, ns) += at_takeoff.middleRows(ns, ns);
  terminal_flight.row(2 * nq) += at_takeoff.row(2 * ns);
  flight.status = flight.backward(terminal_flight, first, count, tolerance);
}

void AdjointGradient::Impl::runPhases() {
  if (opt.phase_executor != nullptr) {
    opt.phase_executor->runBoth(*this);
  } else {
    run(0);
    run(1);
  }
}

AdjointStatus AdjointGradient::Impl::phaseStatus() const {
  // A cancellation stops both phases; it is reported as such, whichever saw it first.
  for (const PhaseIntegration* part : integrations)
    if (!part->status.ok && part->status.cancelled) return part->status;
  for (const PhaseIntegration* part : integrations)
    if (!part->status.ok) return part->status;
  return {};
}

AdjointGradient::AdjointGradient(const GaitProblem& problem, int nodes,
                                 const AdjointOptions& options) {
  if (nodes < 2) throw std::invalid_argument("AdjointGradient: at least 2 control nodes");
  if (!(options.rtol > 0.0) || !(options.atol > 0.0) || !(options.rtol_adjoint > 0.0) ||
      !(options.atol_adjoint > 0.0))
    throw std::invalid_argument("AdjointGradient: tolerances must be positive");
  if (!(options.jacobian_tolerance > 0.0) || !(options.integral_tolerance >= 0.0))
    throw std::invalid_argument("AdjointGradient: tolerances must be positive");
  if (options.max_steps <= 0 || options.checkpoint_steps <= 0 || options.max_stored_steps <= 0)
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
                                               Eigen::MatrixXd& dc_dV, double costate_tolerance) {
  Impl& m = *impl_;
  AdjointStatus status = m.forward(z0p, V, value, true, m.opt.rtol, m.opt.atol);
  if (!status.ok) return status;
  status =
      m.backward(1, m.nc, costate_tolerance > 0.0 ? costate_tolerance : m.opt.jacobian_tolerance);
  if (!status.ok) return status;
  return m.jacobianFromColumns(dc_dz0p, dc_dV);
}

}  // namespace gaitopt
