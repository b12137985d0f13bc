#include "core/dynamics/crba.hpp"

#include <cassert>

#include "core/dynamics/kinematics.hpp"

namespace gaitopt {

const Eigen::MatrixXd& crba(const Model& model, Workspace& ws,
                            const Eigen::Ref<const Eigen::VectorXd>& q) {
  assert(q.size() == model.nq &&
         ws.nq == model.nq);  // sizes of the documented arguments (debug builds)
  forwardPass<double>(model, ws.tree, q.data(), nullptr, nullptr, kLocalOnly);
  return crbaFromPlacements(model, ws);
}

const Eigen::MatrixXd& crbaFromPlacements(const Model& model, Workspace& ws) {
  const int nb = static_cast<int>(model.bodies.size());
  // Backward: composite inertia of each subtree, in the subtree root's frame.
  for (int i = 0; i < nb; ++i) ws.composite[i] = model.bodies[i].inertia_B;
  for (int i = nb - 1; i > 0; --i) {
    const int parent = model.bodies[i].parent;
    if (parent < 0) continue;
    ws.composite[parent] += model.bodies[i].translation_only
                                ? spatial::actTranslation(ws.tree.parentMbody[i].p, ws.composite[i])
                                : spatial::act(ws.tree.parentMbody[i], ws.composite[i]);
  }
  // For each joint: the force needed to accelerate its subtree along the joint axis, seen by
  // every joint on the way to the root, gives one row and column of H.
  for (int i = 0; i < nb; ++i) {
    const Body& body = model.bodies[i];
    const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
    const spatial::Motion<double> s = body.joint_type == JointType::kRevolute
                                          ? spatial::Motion<double>{body.axis_B, zero}
                                          : spatial::Motion<double>{zero, body.axis_B};
    spatial::Force<double> F = spatial::apply(ws.composite[i], s);
    for (int j = i;;) {
      const Body& bj = model.bodies[j];
      const double h =
          bj.joint_type == JointType::kRevolute ? bj.axis_B.dot(F.n) : bj.axis_B.dot(F.f);
      ws.H(body.coordinate, bj.coordinate) = h;
      ws.H(bj.coordinate, body.coordinate) = h;
      if (bj.parent < 0) break;
      F = bj.translation_only ? spatial::actTranslation(ws.tree.parentMbody[j].p, F)
                              : spatial::act(ws.tree.parentMbody[j], F);
      j = bj.parent;
    }
  }
  return ws.H;
}

}  // namespace gaitopt
