// Kinematics of contact points (point feet): world position, velocity, classical acceleration,
// the point Jacobian Jc = [J, R, I] of eq. 3 and its time derivative (eq. 4).
//
// All in world axes [m, m/s, m/s^2]. Jacobians have Model::contact_dim rows: (x, z) for a
// planar base, (x, y, z) for a free one.
#pragma once

#include <Eigen/Core>

#include "core/dynamics/workspace.hpp"
#include "core/model/model.hpp"

namespace gaitopt {

// World position of contact point `contact` (index into Model::contacts), after forwardPass.
template <typename S>
spatial::Vec3<S> contactPosition(const Model& model, const TreeData<S>& tree, int contact) {
  const ContactPoint& c = model.contacts[contact];
  const spatial::Placement<S>& X = tree.worldMbody[c.body];
  return X.R * c.point_B + X.p;
}

// World velocity of the contact point, after forwardPass with velocities.
template <typename S>
spatial::Vec3<S> contactVelocity(const Model& model, const TreeData<S>& tree, int contact) {
  const ContactPoint& c = model.contacts[contact];
  const spatial::Motion<S>& v = tree.v[c.body];
  return tree.worldMbody[c.body].R * (v.v + v.w.cross(c.point_B));
}

// World classical acceleration of the contact point, after forwardPass with accelerations and
// no gravity offset.
template <typename S>
spatial::Vec3<S> contactAcceleration(const Model& model, const TreeData<S>& tree, int contact) {
  const ContactPoint& c = model.contacts[contact];
  const spatial::Motion<S>& v = tree.v[c.body];
  const spatial::Motion<S>& a = tree.a[c.body];
  const spatial::Vec3<S> v_point = v.v + v.w.cross(c.point_B);
  return tree.worldMbody[c.body].R * (a.v + a.w.cross(c.point_B) + v.w.cross(v_point));
}

// Point Jacobian of the contact, d(position)/dx (contact_dim x nq), into ws.Jc; needs
// forwardKinematics at q. Its base-position block is the identity (eq. 3: Jc = [J, R, I]).
const Eigen::MatrixXd& contactJacobian(const Model& model, Workspace& ws, int contact);

// Time derivative of the point Jacobian at (q, qd), into ws.Jc_dot; needs forwardKinematics at
// (q, qd). Jc_dot * qd is the contact acceleration at zero xddot (eq. 4).
const Eigen::MatrixXd& contactJacobianTimeDerivative(const Model& model, Workspace& ws,
                                                     int contact);

// d(contact velocity)/dx at (x, xd) (contact_dim x nq), into ws.dvc_dx, by forward-mode
// differentiation of the velocity pass; d(contact velocity)/dxd is Jc itself.
const Eigen::MatrixXd& contactVelocityDerivative(const Model& model, Workspace& ws, int contact,
                                                 const Eigen::Ref<const Eigen::VectorXd>& x,
                                                 const Eigen::Ref<const Eigen::VectorXd>& xd);

}  // namespace gaitopt
