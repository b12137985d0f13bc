#include "core/dynamics/contact_kinematics.hpp"

#include "core/dynamics/kinematics.hpp"

namespace gaitopt {

const Eigen::MatrixXd& contactJacobian(const Model& model, Workspace& ws, int contact) {
  const Eigen::Vector3d y = contactPosition(model, ws.tree, contact);
  ws.Jc.setZero();
  // Only the joints between the contact's body and the world move the point.
  for (int j = model.contacts[contact].body; j >= 0; j = model.bodies[j].parent) {
    const Body& body = model.bodies[j];
    const spatial::Placement<double>& X = ws.tree.worldMbody[j];
    const Eigen::Vector3d axis = X.R * body.axis_B;
    const Eigen::Vector3d col =
        body.joint_type == JointType::kRevolute ? Eigen::Vector3d(axis.cross(y - X.p)) : axis;
    for (int r = 0; r < ws.nc; ++r) ws.Jc(r, body.coordinate) = col(model.contactAxis(r));
  }
  return ws.Jc;
}

const Eigen::MatrixXd& contactJacobianTimeDerivative(const Model& model, Workspace& ws,
                                                     int contact) {
  const Eigen::Vector3d y = contactPosition(model, ws.tree, contact);
  const Eigen::Vector3d y_dot = contactVelocity(model, ws.tree, contact);
  ws.Jc_dot.setZero();
  for (int j = model.contacts[contact].body; j >= 0; j = model.bodies[j].parent) {
    const Body& body = model.bodies[j];
    const spatial::Placement<double>& X = ws.tree.worldMbody[j];
    const Eigen::Vector3d axis = X.R * body.axis_B;
    const Eigen::Vector3d omega = X.R * ws.tree.v[j].w;  // the axis turns with body j
    const Eigen::Vector3d axis_dot = omega.cross(axis);
    Eigen::Vector3d col = axis_dot;
    if (body.joint_type == JointType::kRevolute) {
      const Eigen::Vector3d origin_dot = X.R * ws.tree.v[j].v;
      col = axis_dot.cross(y - X.p) + axis.cross(y_dot - origin_dot);
    }
    for (int r = 0; r < ws.nc; ++r) ws.Jc_dot(r, body.coordinate) = col(model.contactAxis(r));
  }
  return ws.Jc_dot;
}

const Eigen::MatrixXd& contactVelocityDerivative(const Model& model, Workspace& ws, int contact,
                                                 const Eigen::Ref<const Eigen::VectorXd>& x,
                                                 const Eigen::Ref<const Eigen::VectorXd>& xd) {
  const int nq = model.nq;
  for (int i = 0; i < nq; ++i) ws.qd_ad(i) = constantDual(xd(i));
  for (int start = 0; start < nq; start += kDualDirections) {
    const int count = std::min(kDualDirections, nq - start);
    for (int i = 0; i < nq; ++i) ws.q_ad(i) = constantDual(x(i));
    for (int k = 0; k < count; ++k) ws.q_ad(start + k).derivatives()(k) = 1.0;
    forwardPass<Dual>(model, ws.tree_ad, ws.q_ad.data(), ws.qd_ad.data(), nullptr,
                      kWorldPlacements);
    const spatial::Vec3<Dual> v = contactVelocity(model, ws.tree_ad, contact);
    for (int r = 0; r < ws.nc; ++r) {
      ws.dvc_dx.row(r).segment(start, count) =
          v(model.contactAxis(r)).derivatives().head(count).transpose();
    }
  }
  return ws.dvc_dx;
}

}  // namespace gaitopt
