#include "core/dynamics/kinematics.hpp"

namespace gaitopt {
namespace {

// Pose of the body frame in the joint frame, for joint coordinate q.
template <typename S>
spatial::Placement<S> jointPlacement(const Body& body, const S& q) {
  if (body.joint_type == JointType::kRevolute) {
    return {spatial::axisRotation(body.axis_B, q), spatial::Vec3<S>::Zero()};
  }
  return {spatial::Mat3<S>::Identity(), body.axis_B * q};
}

// Motion subspace times a joint rate: the joint's contribution to the body's spatial velocity.
template <typename S>
spatial::Motion<S> jointMotion(const Body& body, const S& rate) {
  if (body.joint_type == JointType::kRevolute) {
    return {body.axis_B * rate, spatial::Vec3<S>::Zero()};
  }
  return {spatial::Vec3<S>::Zero(), body.axis_B * rate};
}

}  // namespace

template <typename S>
void forwardPass(const Model& model, TreeData<S>& tree, const S* q, const S* qd, const S* qdd,
                 bool gravity_offset) {
  const spatial::Motion<S> root_a{
      spatial::Vec3<S>::Zero(),
      gravity_offset ? spatial::Vec3<S>(-model.gravity_W.cast<S>()) : spatial::Vec3<S>::Zero()};
  const int nb = static_cast<int>(model.bodies.size());
  for (int i = 0; i < nb; ++i) {
    const Body& body = model.bodies[i];
    const int c = body.coordinate;
    tree.parentMbody[i] = spatial::compose(body.parentMjoint, jointPlacement(body, q[c]));
    tree.worldMbody[i] = body.parent < 0
                             ? tree.parentMbody[i]
                             : spatial::compose(tree.worldMbody[body.parent], tree.parentMbody[i]);
    if (qd == nullptr) continue;
    const spatial::Motion<S> vj = jointMotion(body, qd[c]);
    if (body.parent < 0) {
      tree.v[i] = vj;
    } else {
      const spatial::Motion<S> vp = spatial::actInv(tree.parentMbody[i], tree.v[body.parent]);
      tree.v[i] = {vp.w + vj.w, vp.v + vj.v};
    }
    if (qdd == nullptr) continue;
    // a_i = iX_parent a_parent + S qdd + v_i x (S qd)
    const spatial::Motion<S> ap =
        spatial::actInv(tree.parentMbody[i], body.parent < 0 ? root_a : tree.a[body.parent]);
    const spatial::Motion<S> aj = jointMotion(body, qdd[c]);
    const spatial::Motion<S> coriolis = spatial::cross(tree.v[i], vj);
    tree.a[i] = {ap.w + aj.w + coriolis.w, ap.v + aj.v + coriolis.v};
  }
}

template void forwardPass<double>(const Model&, TreeData<double>&, const double*, const double*,
                                  const double*, bool);
template void forwardPass<Dual>(const Model&, TreeData<Dual>&, const Dual*, const Dual*,
                                const Dual*, bool);

void forwardKinematics(const Model& model, Workspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& q) {
  forwardPass<double>(model, ws.tree, q.data(), nullptr, nullptr, false);
}

void forwardKinematics(const Model& model, Workspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& qd) {
  forwardPass<double>(model, ws.tree, q.data(), qd.data(), nullptr, false);
}

void forwardKinematics(const Model& model, Workspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& qd,
                       const Eigen::Ref<const Eigen::VectorXd>& qdd) {
  forwardPass<double>(model, ws.tree, q.data(), qd.data(), qdd.data(), false);
}

}  // namespace gaitopt
