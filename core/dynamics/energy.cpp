#include "core/dynamics/energy.hpp"

#include "core/dynamics/kinematics.hpp"

namespace gaitopt {

double kineticEnergy(const Model& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& x,
                     const Eigen::Ref<const Eigen::VectorXd>& xd) {
  forwardKinematics(model, ws, x, xd);
  double T = 0.0;
  for (size_t i = 0; i < model.bodies.size(); ++i) {
    const spatial::Motion<double>& v = ws.tree.v[i];
    const spatial::Force<double> h = spatial::apply(model.bodies[i].inertia_B, v);
    T += 0.5 * spatial::power(v, h);
  }
  return T;
}

double potentialEnergy(const Model& model, Workspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& x) {
  forwardKinematics(model, ws, x);
  double V = 0.0;
  for (size_t i = 0; i < model.bodies.size(); ++i) {
    const spatial::Placement<double>& X = ws.tree.worldMbody[i];
    const spatial::Inertia& I = model.bodies[i].inertia_B;
    V -= model.gravity_W.dot(X.R * I.h + I.m * X.p);
  }
  return V;
}

Momentum momentum(const Model& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& x,
                  const Eigen::Ref<const Eigen::VectorXd>& xd) {
  forwardKinematics(model, ws, x, xd);
  Momentum m{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  for (size_t i = 0; i < model.bodies.size(); ++i) {
    const spatial::Placement<double>& X = ws.tree.worldMbody[i];
    const spatial::Inertia& I = model.bodies[i].inertia_B;
    const spatial::Force<double> h_W = spatial::act(X, spatial::apply(I, ws.tree.v[i]));
    m.angular_W += h_W.n;
    m.linear_W += h_W.f;
    m.com_W += X.R * I.h + I.m * X.p;
  }
  m.com_W /= model.total_mass;
  return m;
}

}  // namespace gaitopt
