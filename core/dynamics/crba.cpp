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

namespace {
constexpr int kMaxBaseCoordinates = 6;  // a free base
}  // namespace

const Eigen::MatrixXd& crbaFromPlacements(const Model& model, Workspace& ws) {
  const int nb = static_cast<int>(model.bodies.size());
  // The virtual base bodies come first, one per base coordinate, in a chain ending in the base
  // link; they are massless. So every base coordinate's row of H is its joint axis against the
  // force a subtree needs, taken in the base link's frame (the power is the same in any frame)
  // instead of carried down the chain body by body, and the base block is S^T Ic S there.
  const int base = model.baseBody();
  assert(base >= 0 && base < kMaxBaseCoordinates);
  // Backward: composite inertia of each subtree of the base link, in the subtree root's frame.
  for (int i = base; i < nb; ++i) ws.composite[i] = model.bodies[i].inertia_B;
  for (int i = nb - 1; i > base; --i) {
    const int parent = model.bodies[i].parent;
    ws.composite[parent] += model.bodies[i].translation_only
                                ? spatial::actTranslation(ws.tree.parentMbody[i].p, ws.composite[i])
                                : spatial::act(ws.tree.parentMbody[i], ws.composite[i]);
  }
  // The base coordinates' axes in the base link's frame.
  spatial::Motion<double> axes[kMaxBaseCoordinates];
  spatial::Placement<double> kMbase = spatial::Placement<double>::Identity();
  for (int k = base;; --k) {
    axes[k] = spatial::actInv(kMbase, jointMotion(model.bodies[k], 1.0));
    if (k == 0) break;
    kMbase = spatial::compose(ws.tree.parentMbody[k], kMbase);
  }
  // For each joint: the force needed to accelerate its subtree along the joint axis, seen by
  // every joint on the way to the base link, gives one row and column of H.
  for (int i = base + 1; i < nb; ++i) {
    const Body& body = model.bodies[i];
    spatial::Force<double> F = spatial::apply(ws.composite[i], jointMotion(body, 1.0));
    int j = i;
    do {
      const Body& bj = model.bodies[j];
      const double h =
          bj.joint_type == JointType::kRevolute ? bj.axis_B.dot(F.n) : bj.axis_B.dot(F.f);
      ws.H(body.coordinate, bj.coordinate) = h;
      ws.H(bj.coordinate, body.coordinate) = h;
      F = bj.translation_only ? spatial::actTranslation(ws.tree.parentMbody[j].p, F)
                              : spatial::act(ws.tree.parentMbody[j], F);
      j = bj.parent;
    } while (j != base);
    for (int k = 0; k <= base; ++k) {
      const int c = model.bodies[k].coordinate;
      ws.H(c, body.coordinate) = ws.H(body.coordinate, c) = spatial::power(axes[k], F);
    }
  }
  for (int l = 0; l <= base; ++l) {
    const spatial::Force<double> F = spatial::apply(ws.composite[base], axes[l]);
    for (int k = 0; k <= l; ++k) {
      const int ck = model.bodies[k].coordinate, cl = model.bodies[l].coordinate;
      ws.H(ck, cl) = ws.H(cl, ck) = spatial::power(axes[k], F);
    }
  }
  return ws.H;
}

}  // namespace gaitopt
