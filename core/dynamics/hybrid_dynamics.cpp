#include "core/dynamics/hybrid_dynamics.hpp"

#include <cassert>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/crba.hpp"
#include "core/dynamics/rnea.hpp"
#include "core/dynamics/rnea_derivatives.hpp"
#include "core/dynamics/support_dynamics.hpp"

namespace gaitopt {
namespace {

// The block [H_bb, -Jc_b^T; Jc_b, 0] applied inverse to the right-hand sides (rb, rc), in
// place: rb becomes the base accelerations, rc the ground force (Schur complement on the
// contact, both factors Cholesky). A template so that a single right-hand side keeps its
// vector type: Eigen's triangular solves then take their vector path, not the blocked one.
template <typename Base, typename Contact>
void solveBaseContact(SupportHybrid& out, const Eigen::Ref<const Eigen::MatrixXd>& Jb, Base&& rb,
                      Contact&& rc) {
  // grf = S^-1 (rc - Jb H_bb^-1 rb), b_dd = H_bb^-1 (rb + Jb^T grf)
  out.base_llt.solveInPlace(rb);
  rc.noalias() -= Jb * rb;
  out.gram_llt.solveInPlace(rc);
  rb.noalias() += out.Hinv_JbT * rc;
}

}  // namespace

FlightHybrid::FlightHybrid(const Model& model)
    : xdd(Eigen::VectorXd::Zero(model.nq)),
      n(Eigen::VectorXd::Zero(model.n_actuated)),
      dxdd_dx(Eigen::MatrixXd::Zero(model.nq, model.nq)),
      dxdd_dxd(Eigen::MatrixXd::Zero(model.nq, model.nq)),
      dxdd_du(Eigen::MatrixXd::Zero(model.nq, model.n_actuated)),
      dn_dx(Eigen::MatrixXd::Zero(model.n_actuated, model.nq)),
      dn_dxd(Eigen::MatrixXd::Zero(model.n_actuated, model.nq)),
      dn_du(Eigen::MatrixXd::Zero(model.n_actuated, model.n_actuated)),
      base_llt(model.nq - model.n_actuated),
      rhs(Eigen::MatrixXd::Zero(model.nq - model.n_actuated, 2 * model.nq)),
      rhs_u(Eigen::MatrixXd::Zero(model.nq - model.n_actuated, model.n_actuated)) {}

bool flightHybridDynamics(const Model& model, Workspace& ws,
                          const Eigen::Ref<const Eigen::VectorXd>& x,
                          const Eigen::Ref<const Eigen::VectorXd>& xd,
                          const Eigen::Ref<const Eigen::VectorXd>& u, FlightHybrid& out) {
  assert(x.size() == model.nq && xd.size() == model.nq && u.size() == model.n_actuated &&
         ws.nq == model.nq);  // sizes of the documented arguments (debug builds)
  const int na = model.n_actuated;
  const int nb = model.nq - na;
  nonLinearEffects(model, ws, x, xd);
  crbaFromPlacements(model, ws);
  out.base_llt.compute(ws.H.bottomRightCorner(nb, nb));
  if (out.base_llt.info() != Eigen::Success) return false;
  auto b_dd = out.xdd.tail(nb);
  b_dd = -ws.bias.tail(nb);
  b_dd.noalias() -= ws.H.bottomLeftCorner(nb, na) * u;
  out.base_llt.solveInPlace(b_dd);
  out.xdd.head(na) = u;
  out.n = ws.bias.head(na);
  out.n.noalias() += ws.H.topLeftCorner(na, na) * u;
  out.n.noalias() += ws.H.topRightCorner(na, nb) * b_dd;
  return out.xdd.allFinite() && out.n.allFinite();
}

bool flightHybridDynamicsDerivatives(const Model& model, Workspace& ws,
                                     const Eigen::Ref<const Eigen::VectorXd>& x,
                                     const Eigen::Ref<const Eigen::VectorXd>& xd,
                                     const Eigen::Ref<const Eigen::VectorXd>& u,
                                     FlightHybrid& out) {
  if (!flightHybridDynamics(model, ws, x, xd, u, out)) return false;
  const int nq = model.nq;
  const int na = model.n_actuated;
  const int nb = nq - na;
  // tau = H xdd + bias is (n, 0): differentiated at fixed xdd, its base rows are balanced by
  // H_bb d b_dd, its joint rows give d n. The bias's pass left the world placements at x.
  rneaDerivativesFromPlacements(model, ws, xd, out.xdd);
  out.rhs = -ws.dtau_dstate.bottomRows(nb);
  out.base_llt.solveInPlace(out.rhs);
  out.dxdd_dx.bottomRows(nb) = out.rhs.leftCols(nq);
  out.dxdd_dxd.bottomRows(nb) = out.rhs.rightCols(nq);
  out.dn_dx = ws.dtau_dstate.topLeftCorner(na, nq);
  out.dn_dx.noalias() += ws.H.topRightCorner(na, nb) * out.rhs.leftCols(nq);
  out.dn_dxd = ws.dtau_dstate.topRightCorner(na, nq);
  out.dn_dxd.noalias() += ws.H.topRightCorner(na, nb) * out.rhs.rightCols(nq);
  // u enters through H_ba u in the base rows and H_aa u in the joint rows.
  out.rhs_u = -ws.H.bottomLeftCorner(nb, na);
  out.base_llt.solveInPlace(out.rhs_u);
  out.dxdd_du.topRows(na).setIdentity();
  out.dxdd_du.bottomRows(nb) = out.rhs_u;
  out.dn_du = ws.H.topLeftCorner(na, na);
  out.dn_du.noalias() += ws.H.topRightCorner(na, nb) * out.rhs_u;
  return out.dxdd_dx.allFinite() && out.dxdd_dxd.allFinite() && out.dn_dx.allFinite() &&
         out.dn_dxd.allFinite();
}

SupportHybrid::SupportHybrid(const Model& model)
    : x(Eigen::VectorXd::Zero(model.nq)),
      xd(Eigen::VectorXd::Zero(model.nq)),
      xdd(Eigen::VectorXd::Zero(model.nq)),
      n(Eigen::VectorXd::Zero(model.n_actuated)),
      grf(Eigen::VectorXd::Zero(model.contact_dim())),
      dxdd_dxs(Eigen::MatrixXd::Zero(model.n_support(), model.n_support())),
      dxdd_dxsd(Eigen::MatrixXd::Zero(model.n_support(), model.n_support())),
      dxdd_du(Eigen::MatrixXd::Zero(model.n_support(), model.n_actuated)),
      dn_dxs(Eigen::MatrixXd::Zero(model.n_actuated, model.n_support())),
      dn_dxsd(Eigen::MatrixXd::Zero(model.n_actuated, model.n_support())),
      dn_du(Eigen::MatrixXd::Zero(model.n_actuated, model.n_actuated)),
      dgrf_dxs(Eigen::MatrixXd::Zero(model.contact_dim(), model.n_support())),
      dgrf_dxsd(Eigen::MatrixXd::Zero(model.contact_dim(), model.n_support())),
      dgrf_du(Eigen::MatrixXd::Zero(model.contact_dim(), model.n_actuated)),
      base_llt(model.nq - model.n_actuated),
      gram_llt(model.contact_dim()),
      Hinv_JbT(Eigen::MatrixXd::Zero(model.nq - model.n_actuated, model.contact_dim())),
      gram(Eigen::MatrixXd::Zero(model.contact_dim(), model.contact_dim())),
      rhs_b(Eigen::MatrixXd::Zero(model.nq - model.n_actuated,
                                  2 * model.n_support() + model.n_actuated)),
      rhs_c(Eigen::MatrixXd::Zero(model.contact_dim(), 2 * model.n_support() + model.n_actuated)) {}

bool supportHybridDynamics(const Model& model, Workspace& ws, int stance,
                           const Eigen::Ref<const Eigen::VectorXd>& x_s,
                           const Eigen::Ref<const Eigen::VectorXd>& xd_s,
                           const Eigen::Ref<const Eigen::VectorXd>& u, SupportHybrid& out) {
  assert(x_s.size() == model.n_support() && xd_s.size() == model.n_support() &&
         u.size() == model.n_actuated && stance >= 0 &&
         stance < static_cast<int>(model.contacts.size()) &&
         ws.nq == model.nq);  // sizes of the documented arguments (debug builds)
  const int ns = model.n_support();
  const int na = model.n_actuated;
  const int nb = model.nq - na;
  out.x.head(ns) = x_s;
  out.xd.head(ns) = xd_s;
  completeSupportState<double>(model, ws.tree, stance, out.x, out.xd);
  nonLinearEffectsFromKinematics(model, ws, out.xd);
  crbaFromPlacements(model, ws);
  contactJacobian(model, ws, stance);
  contactJacobianTimeDerivative(model, ws, stance);
  const auto Ja = ws.Jc.leftCols(na);
  const auto Jb = ws.Jc.rightCols(nb);
  out.base_llt.compute(ws.H.bottomRightCorner(nb, nb));
  if (out.base_llt.info() != Eigen::Success) return false;
  out.Hinv_JbT = Jb.transpose();
  out.base_llt.solveInPlace(out.Hinv_JbT);
  out.gram.noalias() = Jb * out.Hinv_JbT;
  out.gram_llt.compute(out.gram);
  if (out.gram_llt.info() != Eigen::Success) return false;

  auto rb = out.rhs_b.col(0);
  auto rc = out.rhs_c.col(0);
  rb = -ws.bias.tail(nb);
  rb.noalias() -= ws.H.bottomLeftCorner(nb, na) * u;
  rc.noalias() = -ws.Jc_dot * out.xd;
  rc.noalias() -= Ja * u;
  solveBaseContact(out, Jb, rb, rc);
  out.xdd.head(na) = u;
  out.xdd.tail(nb) = rb;
  out.grf = rc;
  out.n = ws.bias.head(na);
  out.n.noalias() += ws.H.topLeftCorner(na, na) * u;
  out.n.noalias() += ws.H.topRightCorner(na, nb) * rb;
  out.n.noalias() -= Ja.transpose() * rc;
  return out.xdd.allFinite() && out.grf.allFinite() && out.n.allFinite();
}

bool supportHybridDynamicsDerivatives(const Model& model, Workspace& ws, int stance,
                                      const Eigen::Ref<const Eigen::VectorXd>& x_s,
                                      const Eigen::Ref<const Eigen::VectorXd>& xd_s,
                                      const Eigen::Ref<const Eigen::VectorXd>& u,
                                      SupportHybrid& out) {
  if (!supportHybridDynamics(model, ws, stance, x_s, xd_s, u, out)) return false;
  const int ns = model.n_support();
  const int na = model.n_actuated;
  const int nb = model.nq - na;
  const int no = model.n_orientation;
  // The residuals (H xdd + b - Jc^T grf - [n; 0], Jc xdd + Jc_dot xd) differentiated at fixed
  // (xdd, grf, n); their base and contact rows fix d b_dd and d grf, their joint rows d n.
  supportResidualDerivatives(model, ws, stance, out.xd, out.xdd, out.grf);
  const auto Ja = ws.Jc.leftCols(na);
  const auto Jb = ws.Jc.rightCols(nb);
  auto rb = out.rhs_b.leftCols(2 * ns);
  auto rc = out.rhs_c.leftCols(2 * ns);
  rb = -ws.dres_dstate.bottomRows(nb).leftCols(2 * ns);
  rc = -ws.dcon_dstate.leftCols(2 * ns);
  // u enters through H_ba u and Jc_a u.
  auto ub = out.rhs_b.rightCols(na);
  auto uc = out.rhs_c.rightCols(na);
  ub = -ws.H.bottomLeftCorner(nb, na);
  uc = -Ja;
  solveBaseContact(out, Jb, out.rhs_b, out.rhs_c);

  out.dxdd_dxs.bottomRows(no) = rb.topLeftCorner(no, ns);
  out.dxdd_dxsd.bottomRows(no) = rb.block(0, ns, no, ns);
  out.dxdd_du.topRows(na).setIdentity();
  out.dxdd_du.bottomRows(no) = ub.topRows(no);
  out.dgrf_dxs = rc.leftCols(ns);
  out.dgrf_dxsd = rc.middleCols(ns, ns);
  out.dgrf_du = uc;
  // d n = d res_a + H_ab d b_dd - Jc_a^T d grf
  out.dn_dxs = ws.dres_dstate.topLeftCorner(na, ns);
  out.dn_dxsd = ws.dres_dstate.block(0, ns, na, ns);
  out.dn_dxs.noalias() += ws.H.topRightCorner(na, nb) * rb.leftCols(ns);
  out.dn_dxsd.noalias() += ws.H.topRightCorner(na, nb) * rb.middleCols(ns, ns);
  out.dn_dxs.noalias() -= Ja.transpose() * rc.leftCols(ns);
  out.dn_dxsd.noalias() -= Ja.transpose() * rc.middleCols(ns, ns);
  out.dn_du = ws.H.topLeftCorner(na, na);
  out.dn_du.noalias() += ws.H.topRightCorner(na, nb) * ub;
  out.dn_du.noalias() -= Ja.transpose() * uc;
  return out.dxdd_dxs.allFinite() && out.dxdd_dxsd.allFinite() && out.dn_dxs.allFinite() &&
         out.dn_dxsd.allFinite() && out.dgrf_dxs.allFinite();
}

}  // namespace gaitopt
