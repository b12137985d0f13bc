#include "core/dynamics/rnea.hpp"

#include <cassert>

#include "core/dynamics/kinematics.hpp"

namespace gaitopt {

template <typename S>
void rneaPass(const Model& model, TreeData<S>& tree, const S* q, const S* qd, const S* qdd,
              unsigned flags, int contact, const S* contact_force) {
  forwardPass<S>(model, tree, q, qd, qdd, contact >= 0 ? flags | kWorldPlacements : flags);
  const int nb = static_cast<int>(model.bodies.size());
  const int base = model.baseBody();
  // Forward: each body's inertial force I a + v x* I v (none on the massless virtual bodies).
  for (int i = 0; i < base; ++i) tree.f[i] = spatial::Force<S>::Zero();
  for (int i = base; i < nb; ++i) {
    const spatial::Inertia& I = model.bodies[i].inertia_B;
    const spatial::Force<S> ma = spatial::apply(I, tree.a[i]);
    const spatial::Force<S> gyro = spatial::crossForce(tree.v[i], spatial::apply(I, tree.v[i]));
    tree.f[i] = {ma.n + gyro.n, ma.f + gyro.f};
  }
  if (contact >= 0) {
    // The ground pushes on the body: subtract the external force, moved to the body origin.
    const ContactPoint& c = model.contacts[contact];
    spatial::Vec3<S> f_W = spatial::Vec3<S>::Zero();
    for (int r = 0; r < model.contact_dim(); ++r) f_W(model.contactAxis(r)) = contact_force[r];
    const spatial::Vec3<S> f_B = tree.worldMbody[c.body].R.transpose() * f_W;
    tree.f[c.body].f -= f_B;
    tree.f[c.body].n -= c.point_B.cross(f_B);
  }
  // Backward: project on the joint axis, pass the rest to the parent.
  for (int i = nb - 1; i >= 0; --i) {
    const Body& body = model.bodies[i];
    const spatial::Force<S>& f = tree.f[i];
    tree.tau(body.coordinate) =
        body.joint_type == JointType::kRevolute ? body.axis_B.dot(f.n) : body.axis_B.dot(f.f);
    if (body.parent >= 0) {
      const spatial::Force<S> fp = body.translation_only
                                       ? spatial::actTranslation(tree.parentMbody[i].p, f)
                                       : spatial::act(tree.parentMbody[i], f);
      tree.f[body.parent].n += fp.n;
      tree.f[body.parent].f += fp.f;
    }
  }
}

template void rneaPass<double>(const Model&, TreeData<double>&, const double*, const double*,
                               const double*, unsigned, int, const double*);
template void rneaPass<Dual>(const Model&, TreeData<Dual>&, const Dual*, const Dual*, const Dual*,
                             unsigned, int, const Dual*);

const Eigen::VectorXd& rnea(const Model& model, Workspace& ws,
                            const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& qd,
                            const Eigen::Ref<const Eigen::VectorXd>& qdd) {
  assert(q.size() == model.nq && qd.size() == model.nq && qdd.size() == model.nq &&
         ws.nq == model.nq);  // sizes of the documented arguments (debug builds)
  rneaPass<double>(model, ws.tree, q.data(), qd.data(), qdd.data(),
                   kGravityOffset | kWorldPlacements, -1, nullptr);
  ws.tau = ws.tree.tau;
  return ws.tau;
}

const Eigen::VectorXd& nonLinearEffects(const Model& model, Workspace& ws,
                                        const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& qd) {
  assert(q.size() == model.nq && qd.size() == model.nq &&
         ws.nq == model.nq);  // sizes of the documented arguments (debug builds)
  rneaPass<double>(model, ws.tree, q.data(), qd.data(), ws.zeros.data(),
                   kGravityOffset | kWorldPlacements, -1, nullptr);
  ws.bias = ws.tree.tau;
  return ws.bias;
}

const Eigen::VectorXd& nonLinearEffectsFromKinematics(const Model& model, Workspace& ws,
                                                      const Eigen::Ref<const Eigen::VectorXd>& qd) {
  assert(qd.size() == model.nq && ws.nq == model.nq);  // documented sizes (debug builds)
  rneaPass<double>(model, ws.tree, nullptr, qd.data(), ws.zeros.data(),
                   kGravityOffset | kWorldPlacements | kAccelerationsOnly, -1, nullptr);
  ws.bias = ws.tree.tau;
  return ws.bias;
}

}  // namespace gaitopt
