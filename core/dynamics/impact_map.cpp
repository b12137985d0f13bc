#include "core/dynamics/impact_map.hpp"

#include <cassert>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/contact_solve.hpp"
#include "core/dynamics/crba.hpp"
#include "core/dynamics/inertia_factorization.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/rnea.hpp"
#include "core/dynamics/rnea_derivatives.hpp"

namespace gaitopt {

ImpactMap::ImpactMap(const Model& model)
    : xd_post(Eigen::VectorXd::Zero(model.nq)),
      impulse(Eigen::VectorXd::Zero(model.contact_dim())),
      dxdpost_dx(Eigen::MatrixXd::Zero(model.nq, model.nq)),
      dxdpost_dxd(Eigen::MatrixXd::Zero(model.nq, model.nq)),
      dimpulse_dx(Eigen::MatrixXd::Zero(model.contact_dim(), model.nq)),
      dimpulse_dxd(Eigen::MatrixXd::Zero(model.contact_dim(), model.nq)) {}

bool impactMap(const Model& model, Workspace& ws, int contact,
               const Eigen::Ref<const Eigen::VectorXd>& x,
               const Eigen::Ref<const Eigen::VectorXd>& xd_pre, ImpactMap& out) {
  assert(x.size() == model.nq && xd_pre.size() == model.nq && contact >= 0 &&
         contact < static_cast<int>(model.contacts.size()) &&
         ws.nq == model.nq);  // sizes of the documented arguments (debug builds)
  forwardKinematics(model, ws, x);
  crbaFromPlacements(model, ws);
  const bool inertia_ok = factorInertiaMatrix(model, ws);
  contactJacobian(model, ws, contact);
  if (!inertia_ok || !factorContactSystem(model, ws)) return false;
  // [H -Jc^T; Jc 0] [xd_post - xd_pre; F] = [0; -Jc xd_pre]  (eq. 28)
  out.xd_post.setZero();
  out.impulse.noalias() = -ws.Jc * xd_pre;
  solveContactSystem(model, ws, out.xd_post, out.impulse);
  out.xd_post += xd_pre;
  return out.xd_post.allFinite();
}

void impactResidualDerivatives(const Model& model, Workspace& ws, int contact,
                               const Eigen::Ref<const Eigen::VectorXd>& x,
                               const Eigen::Ref<const Eigen::VectorXd>& xd_pre,
                               const ImpactMap& out) {
  const int nq = model.nq;
  // The first residual is inverse dynamics without gravity at zero velocity and acceleration
  // xd_post - xd_pre, the impulse as the contact force; the second the contact velocity.
  ws.tau = out.xd_post - xd_pre;  // scratch: the velocity jump
  ws.dres_dstate.leftCols(nq) =
      rneaDerivatives(model, ws, x, ws.zeros, ws.tau, contact, out.impulse.data(), kLocalOnly)
          .leftCols(nq);
  // The call before left the world placements at x in ws.tree.
  rneaDerivativesFromPlacements(model, ws, out.xd_post, ws.zeros, -1, nullptr, kLocalOnly);
  contactMotionDerivatives(model, ws, contact);
  ws.dcon_dstate.leftCols(nq) = ws.dvc_dstate.leftCols(nq);
}

void impactResidualDerivativesAD(const Model& model, Workspace& ws, int contact,
                                 const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>& xd_pre,
                                 const ImpactMap& out) {
  const int nq = model.nq;
  const int nc = model.contact_dim();
  for (int i = 0; i < nq; ++i) ws.qdd_ad(i) = constantDual(out.xd_post(i) - xd_pre(i));
  Dual impulse_ad[3];
  for (int r = 0; r < nc; ++r) impulse_ad[r] = constantDual(out.impulse(r));
  for (int start = 0; start < nq; start += kDualDirections) {
    const int count = std::min(kDualDirections, nq - start);
    for (int i = 0; i < nq; ++i) {
      ws.q_ad(i) = constantDual(x(i));
      ws.qd_ad(i) = constantDual(0.0);
    }
    for (int k = 0; k < count; ++k) ws.q_ad(start + k).derivatives()(k) = 1.0;
    rneaPass<Dual>(model, ws.tree_ad, ws.q_ad.data(), ws.qd_ad.data(), ws.qdd_ad.data(), kLocalOnly,
                   contact, impulse_ad);
    for (int i = 0; i < nq; ++i) {
      ws.dres_dstate.row(i).segment(start, count) =
          ws.tree_ad.tau(i).derivatives().head(count).transpose();
    }
    for (int i = 0; i < nq; ++i) ws.qd_ad(i) = constantDual(out.xd_post(i));
    forwardPass<Dual>(model, ws.tree_ad, ws.q_ad.data(), ws.qd_ad.data(), nullptr,
                      kWorldPlacements);
    const spatial::Vec3<Dual> v_c = contactVelocity(model, ws.tree_ad, contact);
    for (int r = 0; r < nc; ++r) {
      ws.dcon_dstate.row(r).segment(start, count) =
          v_c(model.contactAxis(r)).derivatives().head(count).transpose();
    }
  }
}

bool impactMapDerivatives(const Model& model, Workspace& ws, int contact,
                          const Eigen::Ref<const Eigen::VectorXd>& x,
                          const Eigen::Ref<const Eigen::VectorXd>& xd_pre, ImpactMap& out) {
  if (!impactMap(model, ws, contact, x, xd_pre, out)) return false;
  const int nq = model.nq;
  impactResidualDerivatives(model, ws, contact, x, xd_pre, out);
  auto dxd = ws.mat_q.leftCols(nq);
  auto dF = ws.mat_c.leftCols(nq);
  dxd = ws.dres_dstate.leftCols(nq);
  dF = ws.dcon_dstate.leftCols(nq);
  solveContactSystem(model, ws, dxd, dF);
  out.dxdpost_dx = -dxd;
  out.dimpulse_dx = -dF;

  // d/d xd_pre: K^-1 [H; 0] = [I - H^-1 Jc^T Omega Jc; -Omega Jc].
  out.dimpulse_dxd = -ws.Jc;
  ws.gram_llt.solveInPlace(out.dimpulse_dxd);
  out.dxdpost_dxd.setIdentity();
  out.dxdpost_dxd.noalias() += ws.Hinv_JcT * out.dimpulse_dxd;
  return out.dxdpost_dx.allFinite();
}

}  // namespace gaitopt
