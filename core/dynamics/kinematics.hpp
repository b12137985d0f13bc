// Forward kinematics: placement, spatial velocity and spatial acceleration of every body.
#pragma once

#include <Eigen/Core>

#include "core/dynamics/workspace.hpp"
#include "core/model/model.hpp"

namespace gaitopt {

// What a forward pass computes besides the placements in the parent body.
enum PassFlags : unsigned {
  kLocalOnly = 0,
  // Start accelerations from a root acceleration of -gravity (the RNEA trick that puts gravity
  // into every body's inertial force); without it accelerations are the true ones.
  kGravityOffset = 1u << 0,
  // Also the placements in the world (contact kinematics and contact forces need them).
  kWorldPlacements = 1u << 1,
  // The placements (both) and velocities are already in the tree, at q and qd (as
  // translateBase leaves them): compute the accelerations alone.
  kAccelerationsOnly = 1u << 2,
};

// Motion subspace times a joint rate, in the body's frame: the joint's contribution to the
// body's spatial velocity (a rate of 1: the joint's axis as a motion).
template <typename S>
spatial::Motion<S> jointMotion(const Body& body, const S& rate) {
  if (body.joint_type == JointType::kRevolute) {
    return {body.axis_B * rate, spatial::Vec3<S>::Zero()};
  }
  return {spatial::Vec3<S>::Zero(), body.axis_B * rate};
}

// The recursive forward pass over the tree, in scalar S (double or Dual), from raw coordinate
// arrays of length nq (qd, qdd may be null to stop after placements or velocities).
template <typename S>
void forwardPass(const Model& model, TreeData<S>& tree, const S* q, const S* qd, const S* qdd,
                 unsigned flags);

extern template void forwardPass<double>(const Model&, TreeData<double>&, const double*,
                                         const double*, const double*, unsigned);
extern template void forwardPass<Dual>(const Model&, TreeData<Dual>&, const Dual*, const Dual*,
                                       const Dual*, unsigned);

// A forward pass's placements (both, world ones included) and velocities moved to the base
// translations and rates in q, qd (nq each; the rest of q, qd as in that pass). The translations
// are the tree's first joints, along the world axes, so below them every world placement moves
// with the translation and every velocity gains its rate (in the body's axes): the same tree as
// a pass at (q, qd), for one rotation of a vector per body instead of a pass.
template <typename S>
void translateBase(const Model& model, TreeData<S>& tree, const S* q, const S* qd);

extern template void translateBase<double>(const Model&, TreeData<double>&, const double*,
                                           const double*);
extern template void translateBase<Dual>(const Model&, TreeData<Dual>&, const Dual*, const Dual*);

// Placements of every body, in the parent and in the world, at coordinates q (nq) into ws.tree.
void forwardKinematics(const Model& model, Workspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& q);
// Placements and spatial velocities at (q, qd).
void forwardKinematics(const Model& model, Workspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& qd);
// Placements, velocities and true accelerations (no gravity offset) at (q, qd, qdd).
void forwardKinematics(const Model& model, Workspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& qd,
                       const Eigen::Ref<const Eigen::VectorXd>& qdd);

}  // namespace gaitopt
