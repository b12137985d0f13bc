#include "core/dynamics/support_dynamics.hpp"

#include <cassert>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/contact_solve.hpp"
#include "core/dynamics/crba.hpp"
#include "core/dynamics/inertia_factorization.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/rnea.hpp"
#include "core/dynamics/rnea_derivatives.hpp"

namespace gaitopt {

template <typename S>
void completeSupportState(const Model& model, TreeData<S>& tree, int stance, VectorX<S>& q,
                          VectorX<S>& qd) {
  const int ns = model.n_support();
  // The base translations are the first joints of the tree, so y = h(theta, phi) + p.
  q.tail(model.n_position).setZero();
  qd.tail(model.n_position).setZero();
  forwardPass<S>(model, tree, q.data(), qd.data(), nullptr, kWorldPlacements);
  const spatial::Vec3<S> h = contactPosition(model, tree, stance);
  const spatial::Vec3<S> h_dot = contactVelocity(model, tree, stance);
  for (int r = 0; r < model.n_position; ++r) {
    q(ns + r) = -h(model.contactAxis(r));
    qd(ns + r) = -h_dot(model.contactAxis(r));
  }
  translateBase<S>(model, tree, q.data(), qd.data());
}

template void completeSupportState<double>(const Model&, TreeData<double>&, int, VectorX<double>&,
                                           VectorX<double>&);
template void completeSupportState<Dual>(const Model&, TreeData<Dual>&, int, VectorX<Dual>&,
                                         VectorX<Dual>&);

SupportDynamics::SupportDynamics(const Model& model)
    : x(Eigen::VectorXd::Zero(model.nq)),
      xd(Eigen::VectorXd::Zero(model.nq)),
      xdd(Eigen::VectorXd::Zero(model.nq)),
      grf(Eigen::VectorXd::Zero(model.contact_dim())),
      dxdd_dxs(Eigen::MatrixXd::Zero(model.n_support(), model.n_support())),
      dxdd_dxsd(Eigen::MatrixXd::Zero(model.n_support(), model.n_support())),
      dxdd_dn(Eigen::MatrixXd::Zero(model.n_support(), model.n_actuated)),
      dgrf_dxs(Eigen::MatrixXd::Zero(model.contact_dim(), model.n_support())),
      dgrf_dxsd(Eigen::MatrixXd::Zero(model.contact_dim(), model.n_support())),
      dgrf_dn(Eigen::MatrixXd::Zero(model.contact_dim(), model.n_actuated)) {}

bool supportForwardDynamics(const Model& model, Workspace& ws, int stance,
                            const Eigen::Ref<const Eigen::VectorXd>& x_s,
                            const Eigen::Ref<const Eigen::VectorXd>& xd_s,
                            const Eigen::Ref<const Eigen::VectorXd>& n, SupportDynamics& out) {
  assert(x_s.size() == model.n_support() && xd_s.size() == model.n_support() &&
         n.size() == model.n_actuated && stance >= 0 &&
         stance < static_cast<int>(model.contacts.size()) &&
         ws.nq == model.nq);  // sizes of the documented arguments (debug builds)
  const int ns = model.n_support();
  out.x.head(ns) = x_s;
  out.xd.head(ns) = xd_s;
  completeSupportState<double>(model, ws.tree, stance, out.x, out.xd);

  nonLinearEffectsFromKinematics(model, ws, out.xd);
  crbaFromPlacements(model, ws);
  const bool inertia_ok = factorInertiaMatrix(model, ws);
  contactJacobian(model, ws, stance);
  contactJacobianTimeDerivative(model, ws, stance);
  if (!inertia_ok || !factorContactSystem(model, ws)) return false;

  // [H -Jc^T; Jc 0] [xdd; grf] = [S^T n - b; -Jc_dot xd]
  out.xdd = -ws.bias;
  out.xdd.head(model.n_actuated) += n;
  out.grf.noalias() = -ws.Jc_dot * out.xd;
  solveContactSystem(model, ws, out.xdd, out.grf);
  return out.xdd.allFinite() && out.grf.allFinite();
}

void supportResidualDerivativesAD(const Model& model, Workspace& ws, int stance,
                                  const Eigen::Ref<const Eigen::VectorXd>& x_s,
                                  const Eigen::Ref<const Eigen::VectorXd>& xd_s,
                                  const Eigen::Ref<const Eigen::VectorXd>& xdd,
                                  const Eigen::Ref<const Eigen::VectorXd>& grf) {
  const int nq = model.nq;
  const int ns = model.n_support();
  const int nc = model.contact_dim();
  // Residuals of the constrained dynamics at the solution, differentiated w.r.t. the support
  // state through the state completion: d(H xdd + b - Jc^T grf) and d(contact acceleration).
  for (int i = 0; i < nq; ++i) ws.qdd_ad(i) = constantDual(xdd(i));
  Dual grf_ad[3];
  for (int r = 0; r < nc; ++r) grf_ad[r] = constantDual(grf(r));
  for (int start = 0; start < 2 * ns; start += kDualDirections) {
    for (int i = 0; i < ns; ++i) {
      ws.q_ad(i) = constantDual(x_s(i));
      ws.qd_ad(i) = constantDual(xd_s(i));
    }
    const int count = std::min(kDualDirections, 2 * ns - start);
    for (int k = 0; k < count; ++k) {
      const int d = start + k;
      Dual& seeded = d < ns ? ws.q_ad(d) : ws.qd_ad(d - ns);
      seeded.derivatives()(k) = 1.0;
    }
    completeSupportState<Dual>(model, ws.tree_ad, stance, ws.q_ad, ws.qd_ad);
    rneaPass<Dual>(model, ws.tree_ad, ws.q_ad.data(), ws.qd_ad.data(), ws.qdd_ad.data(),
                   kGravityOffset, stance, grf_ad);
    // The RNEA pass offsets every acceleration by -gravity; add it back for the true one.
    const spatial::Vec3<Dual> a_c =
        contactAcceleration(model, ws.tree_ad, stance) + model.gravity_W.cast<Dual>();
    for (int i = 0; i < nq; ++i) {
      ws.dres_dstate.row(i).segment(start, count) =
          ws.tree_ad.tau(i).derivatives().head(count).transpose();
    }
    for (int r = 0; r < nc; ++r) {
      ws.dcon_dstate.row(r).segment(start, count) =
          a_c(model.contactAxis(r)).derivatives().head(count).transpose();
    }
  }
}

void supportResidualDerivatives(const Model& model, Workspace& ws, int stance,
                                const Eigen::Ref<const Eigen::VectorXd>& xd,
                                const Eigen::Ref<const Eigen::VectorXd>& xdd,
                                const Eigen::Ref<const Eigen::VectorXd>& grf) {
  const int nq = model.nq;
  const int ns = model.n_support();
  const int np = model.n_position;
  assert(np == model.contact_dim() && xd.size() == nq);  // documented sizes (debug builds)
  // The full model's derivatives at the completed state, then the completion's chain rule:
  // the base translations are p = -h(x_s) and pd = -Jc_s xd_s (Jc_s: the contact Jacobian's
  // support columns), so dp/dx_s = -Jc_s, dpd/dx_s = -d(Jc_s xd_s)/dx_s, dpd/dxd_s = -Jc_s.
  const Eigen::MatrixXd& D = rneaDerivativesFromPlacements(model, ws, xd, xdd, stance, grf.data());
  contactMotionDerivatives(model, ws, stance);
  const auto Jc_s = ws.dvc_dstate.block(0, nq, np, ns);
  const auto dvc_s = ws.dvc_dstate.leftCols(ns);
  const auto compose = [&](const Eigen::MatrixXd& full, Eigen::MatrixXd& out) {
    const auto by_p = full.middleCols(ns, np);
    const auto by_pd = full.middleCols(nq + ns, np);
    auto out_x = out.leftCols(ns);
    auto out_xd = out.middleCols(ns, ns);
    out_x = full.leftCols(ns);
    out_x.noalias() -= by_p * Jc_s;
    out_x.noalias() -= by_pd * dvc_s;
    out_xd = full.middleCols(nq, ns);
    out_xd.noalias() -= by_pd * Jc_s;
  };
  // (The pd columns vanish for a robot whose base translations are the tree's first joints: a
  // uniform velocity changes neither inertial forces nor the point's acceleration.)
  compose(D, ws.dres_dstate);
  compose(ws.dac_dstate, ws.dcon_dstate);
}

bool supportForwardDynamicsDerivatives(const Model& model, Workspace& ws, int stance,
                                       const Eigen::Ref<const Eigen::VectorXd>& x_s,
                                       const Eigen::Ref<const Eigen::VectorXd>& xd_s,
                                       const Eigen::Ref<const Eigen::VectorXd>& n,
                                       SupportDynamics& out) {
  if (!supportForwardDynamics(model, ws, stance, x_s, xd_s, n, out)) return false;
  const int ns = model.n_support();
  const int na = model.n_actuated;
  supportResidualDerivatives(model, ws, stance, out.xd, out.xdd, out.grf);
  // One solve for every right-hand side: the residuals' state derivatives, then the torques,
  // which enter as [S^T n; 0].
  const int m = 2 * ns + na;
  auto dxdd = ws.rows_q.leftCols(m);
  auto dgrf = ws.cols_c.leftCols(m);
  dxdd.leftCols(2 * ns) = ws.dres_dstate.leftCols(2 * ns);
  dgrf.leftCols(2 * ns) = ws.dcon_dstate.leftCols(2 * ns);
  dxdd.rightCols(na).setZero();
  dxdd.rightCols(na).topRows(na).setIdentity();
  dxdd.rightCols(na) *= -1.0;  // solved as minus, as the state columns
  dgrf.rightCols(na).setZero();
  solveContactSystemRows(model, ws, dxdd, dgrf);
  out.dxdd_dxs = -dxdd.topLeftCorner(ns, ns);
  out.dxdd_dxsd = -dxdd.block(0, ns, ns, ns);
  out.dxdd_dn = -dxdd.block(0, 2 * ns, ns, na);
  out.dgrf_dxs = -dgrf.leftCols(ns);
  out.dgrf_dxsd = -dgrf.middleCols(ns, ns);
  out.dgrf_dn = -dgrf.rightCols(na);
  return out.dxdd_dxs.allFinite() && out.dxdd_dxsd.allFinite() && out.dgrf_dxs.allFinite();
}

}  // namespace gaitopt
