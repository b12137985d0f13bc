#include "core/problem/takeoff_continuity.hpp"

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/support_dynamics.hpp"

namespace gaitopt {

void takeoffResidual(const GaitProblem& p, ProblemWorkspace& ws,
                     const Eigen::Ref<const Eigen::VectorXd>& z1, Eigen::Ref<Eigen::VectorXd> c,
                     Eigen::MatrixXd* dc_dz1) {
  const Model& model = *p.model;
  const int ns = p.ns;
  const int nq = p.nq;
  ws.x.head(ns) = z1.segment(p.xs(), ns);
  ws.xd.head(ns) = z1.segment(p.xsd(), ns);
  completeSupportState<double>(model, ws.dynamics.tree, p.stance, ws.x, ws.xd);
  c.head(nq) = ws.x - z1.segment(p.xf(), nq);
  c.tail(nq) = ws.xd - z1.segment(p.xfd(), nq);
  if (dc_dz1 == nullptr) return;

  // The base rows depend on the support state through p = -h and pd = -(J, R) xd_s (eq. 44).
  const Eigen::MatrixXd& Jc = contactJacobian(model, ws.dynamics, p.stance);
  const Eigen::MatrixXd& dvc = contactVelocityDerivative(model, ws.dynamics, p.stance, ws.x, ws.xd);
  Eigen::MatrixXd& D = *dc_dz1;
  D.setZero();
  const int np = model.n_position;
  D.block(0, p.xs(), ns, ns).setIdentity();
  D.block(ns, p.xs(), np, ns) = -Jc.leftCols(ns);
  D.block(nq, p.xsd(), ns, ns).setIdentity();
  D.block(nq + ns, p.xsd(), np, ns) = -Jc.leftCols(ns);
  D.block(nq + ns, p.xs(), np, ns) = -dvc.leftCols(ns);
  D.block(0, p.xf(), nq, nq).diagonal().setConstant(-1.0);
  D.block(nq, p.xfd(), nq, nq).diagonal().setConstant(-1.0);
}

}  // namespace gaitopt
