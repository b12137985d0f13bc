#include "core/dynamics/kinematics.hpp"

#include <cassert>

namespace gaitopt {
namespace {

// Pose of the body in its parent for joint coordinate q: the joint's fixed placement composed
// with the joint motion, skipping the products a principal axis or an unrotated joint frame
// make trivial.
template <typename S>
spatial::Placement<S> parentPlacement(const Body& body, const S& q) {
  const spatial::Placement<double>& X0 = body.parentMjoint;
  if (body.joint_type == JointType::kPrismatic) {
    return {X0.R.cast<S>(), X0.p + X0.R * (body.axis_B * q)};
  }
  const spatial::Mat3<S> Rj = body.principal_axis >= 0
                                  ? spatial::principalRotation(body.principal_axis, body.axis_B, q)
                                  : spatial::axisRotation(body.axis_B, q);
  if (body.joint_rotation_identity) return {Rj, X0.p.cast<S>()};
  return {X0.R * Rj, X0.p.cast<S>()};
}

}  // namespace

template <typename S>
void forwardPass(const Model& model, TreeData<S>& tree, const S* q, const S* qd, const S* qdd,
                 unsigned flags) {
  const spatial::Motion<S> root_a{spatial::Vec3<S>::Zero(),
                                  (flags & kGravityOffset)
                                      ? spatial::Vec3<S>(-model.gravity_W.cast<S>())
                                      : spatial::Vec3<S>::Zero()};
  const int nb = static_cast<int>(model.bodies.size());
  const bool kinematics_given = (flags & kAccelerationsOnly) != 0;
  for (int i = 0; i < nb; ++i) {
    const Body& body = model.bodies[i];
    const int c = body.coordinate;
    if (!kinematics_given) {
      tree.parentMbody[i] = parentPlacement(body, q[c]);
      if (flags & kWorldPlacements) {
        tree.worldMbody[i] =
            body.parent < 0 ? tree.parentMbody[i]
                            : spatial::compose(tree.worldMbody[body.parent], tree.parentMbody[i]);
      }
    }
    if (qd == nullptr) continue;
    const spatial::Motion<S> vj = jointMotion(body, qd[c]);
    if (!kinematics_given) {
      if (body.parent < 0) {
        tree.v[i] = vj;
      } else {
        const spatial::Motion<S> vp =
            body.translation_only
                ? spatial::actInvTranslation(tree.parentMbody[i].p, tree.v[body.parent])
                : spatial::actInv(tree.parentMbody[i], tree.v[body.parent]);
        tree.v[i] = {vp.w + vj.w, vp.v + vj.v};
      }
    }
    if (qdd == nullptr) continue;
    // a_i = iX_parent a_parent + S qdd + v_i x (S qd)
    const spatial::Motion<S> ap =
        body.translation_only
            ? spatial::actInvTranslation(tree.parentMbody[i].p,
                                         body.parent < 0 ? root_a : tree.a[body.parent])
            : spatial::actInv(tree.parentMbody[i], body.parent < 0 ? root_a : tree.a[body.parent]);
    const spatial::Motion<S> aj = jointMotion(body, qdd[c]);
    const spatial::Motion<S> coriolis = spatial::cross(tree.v[i], vj);
    tree.a[i] = {ap.w + aj.w + coriolis.w, ap.v + aj.v + coriolis.v};
  }
}

template void forwardPass<double>(const Model&, TreeData<double>&, const double*, const double*,
                                  const double*, unsigned);
template void forwardPass<Dual>(const Model&, TreeData<Dual>&, const Dual*, const Dual*,
                                const Dual*, unsigned);

template <typename S>
void translateBase(const Model& model, TreeData<S>& tree, const S* q, const S* qd) {
  const int np = model.n_position;
  const spatial::Vec3<S> p_before = tree.worldMbody[np - 1].p;
  const spatial::Vec3<S> p_dot_before = tree.v[np - 1].v;
  // The translation chain itself, as forwardPass computes it.
  for (int i = 0; i < np; ++i) {
    const Body& body = model.bodies[i];
    assert(body.translation_only && body.parent == i - 1);  // the base's first joints
    const int c = body.coordinate;
    tree.parentMbody[i] = parentPlacement(body, q[c]);
    const spatial::Motion<S> vj = jointMotion(body, qd[c]);
    if (i == 0) {
      tree.worldMbody[i] = tree.parentMbody[i];
      tree.v[i] = vj;
    } else {
      tree.worldMbody[i] = spatial::compose(tree.worldMbody[i - 1], tree.parentMbody[i]);
      const spatial::Motion<S> vp =
          spatial::actInvTranslation(tree.parentMbody[i].p, tree.v[i - 1]);
      tree.v[i] = {vp.w + vj.w, vp.v + vj.v};
    }
  }
  // Below it, the rigid translation of the chain's end (its axes the world's).
  const spatial::Vec3<S> dp = tree.worldMbody[np - 1].p - p_before;
  const spatial::Vec3<S> dp_dot = tree.v[np - 1].v - p_dot_before;
  const int nb = static_cast<int>(model.bodies.size());
  for (int i = np; i < nb; ++i) {
    tree.worldMbody[i].p += dp;
    tree.v[i].v.noalias() += tree.worldMbody[i].R.transpose() * dp_dot;
  }
}

template void translateBase<double>(const Model&, TreeData<double>&, const double*, const double*);
template void translateBase<Dual>(const Model&, TreeData<Dual>&, const Dual*, const Dual*);

void forwardKinematics(const Model& model, Workspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& q) {
  forwardPass<double>(model, ws.tree, q.data(), nullptr, nullptr, kWorldPlacements);
}

void forwardKinematics(const Model& model, Workspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& qd) {
  forwardPass<double>(model, ws.tree, q.data(), qd.data(), nullptr, kWorldPlacements);
}

void forwardKinematics(const Model& model, Workspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& qd,
                       const Eigen::Ref<const Eigen::VectorXd>& qdd) {
  forwardPass<double>(model, ws.tree, q.data(), qd.data(), qdd.data(), kWorldPlacements);
}

}  // namespace gaitopt
