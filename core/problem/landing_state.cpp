#include "core/problem/landing_state.hpp"

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/kinematics.hpp"

namespace gaitopt {

bool landingState(const GaitProblem& p, ProblemWorkspace& ws,
                  const Eigen::Ref<const Eigen::VectorXd>& z0p, Eigen::Ref<Eigen::VectorXd> z0,
                  Eigen::MatrixXd* dz0_dz0p) {
  const Model& model = *p.model;
  const int ns = p.ns;
  const int nq = p.nq;
  const auto xs0 = z0p.head(ns);
  const auto xfd0 = z0p.segment(ns, nq);

  // eq. 22-23: theta_f(0) = K theta_s(0), phi_f(0) = phi_s(0); in 3D the reflection's linear
  // part on (theta, phi), which is its own inverse.
  Eigen::VectorXd& xf0 = ws.x;
  reflectRows(p, ns, xs0, xf0);
  // eq. 24: the base where the landing foot touches (S, L, 0).
  xf0.tail(model.n_position).setZero();
  forwardKinematics(model, ws.dynamics, xf0);
  const Eigen::Vector3d h = contactPosition(model, ws.dynamics.tree, p.landing);
  const Eigen::Vector3d landing_point(p.stride, p.lateral_offset, 0.0);
  for (int r = 0; r < model.contact_dim(); ++r) {
    const int axis = model.contactAxis(r);
    xf0(ns + r) = landing_point(axis) - h(axis);
  }

  // eq. 25: perfectly inelastic landing, then the labels swap.
  const bool ok = dz0_dz0p
                      ? impactMapDerivatives(model, ws.dynamics, p.landing, xf0, xfd0, ws.impact)
                      : impactMap(model, ws.dynamics, p.landing, xf0, xfd0, ws.impact);
  if (!ok) return false;
  z0.segment(p.xs(), ns) = xs0;
  reflectRows(p, ns, ws.impact.xd_post, z0.segment(p.xsd(), ns));
  z0.segment(p.xf(), nq) = xf0;
  z0.segment(p.xfd(), nq) = xfd0;
  z0(p.alpha()) = z0p(ns + nq);
  if (dz0_dz0p == nullptr) return true;

  // eq. 43 and 45: d x_f(0) / d x_s(0) = [K 0; 0 I; -J_land K, -R_land] (in 3D with the
  // reflection's signs on the joints and on yaw and roll).
  Eigen::MatrixXd& dxf = ws.dxf_dxs;
  dxf.setZero();
  for (int i = 0; i < ns; ++i)
    dxf(i, i < model.n_actuated ? p.mirror[i] : i) = p.reflection_sign[i];
  const Eigen::MatrixXd& Jc = contactJacobian(model, ws.dynamics, p.landing);
  dxf.bottomRows(model.n_position).noalias() = -Jc.leftCols(ns) * dxf.topRows(ns);

  Eigen::MatrixXd& D = *dz0_dz0p;
  D.setZero();
  D.block(p.xs(), 0, ns, ns).setIdentity();
  D.block(p.xf(), 0, nq, ns) = dxf;
  D.block(p.xfd(), ns, nq, nq).setIdentity();
  D(p.alpha(), ns + nq) = 1.0;
  // d xd_s(0) = K_l (d xd_post / d x_f(0) * d x_f(0) / d x_s(0), d xd_post / d xd_f(0)): the
  // Gamma and Lambda of eq. 46-48.
  ws.mat.leftCols(ns).noalias() = ws.impact.dxdpost_dx * dxf;
  reflectRows(p, ns, ws.mat.leftCols(ns), D.block(p.xsd(), 0, ns, ns));
  reflectRows(p, ns, ws.impact.dxdpost_dxd, D.block(p.xsd(), ns, ns, nq));
  return true;
}

}  // namespace gaitopt
