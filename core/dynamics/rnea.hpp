// Recursive Newton-Euler inverse dynamics: tau = H(x) xdd + C(x, xd) xd + g(x) - Jc^T f_c.
#pragma once

#include <Eigen/Core>

#include "core/dynamics/workspace.hpp"
#include "core/model/model.hpp"

namespace gaitopt {

// Inverse dynamics in scalar S from raw arrays (nq each) into tree.tau. `flags` are those of
// forwardPass: kGravityOffset includes gravity, kWorldPlacements leaves world placements in
// the tree (always computed when there is a contact force). When `contact` >= 0, the point force
// `contact_force` (contact_dim values, world axes [N]) acts on the robot at that contact point, so
// the result is H xdd + C xd + g - Jc^T f_c.
template <typename S>
void rneaPass(const Model& model, TreeData<S>& tree, const S* q, const S* qd, const S* qdd,
              unsigned flags, int contact, const S* contact_force);

extern template void rneaPass<double>(const Model&, TreeData<double>&, const double*, const double*,
                                      const double*, unsigned, int, const double*);
extern template void rneaPass<Dual>(const Model&, TreeData<Dual>&, const Dual*, const Dual*,
                                    const Dual*, unsigned, int, const Dual*);

// Generalized forces (nq) [N m, N] that produce acceleration qdd at (q, qd), with gravity,
// into ws.tau; leaves placements (parent and world), velocities and accelerations (offset by
// -gravity) in ws.tree. The base rows are the forces the base "joints" would need (zero for a
// motion a free robot can make on its own).
const Eigen::VectorXd& rnea(const Model& model, Workspace& ws,
                            const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& qd,
                            const Eigen::Ref<const Eigen::VectorXd>& qdd);

// The bias C(x, xd) xd + g(x) (nq), i.e. inverse dynamics at zero acceleration, into ws.bias;
// leaves ws.tree as rnea does.
const Eigen::VectorXd& nonLinearEffects(const Model& model, Workspace& ws,
                                        const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& qd);

// The same where ws.tree already holds the placements (world ones included) and velocities at
// (q, qd), as completeSupportState leaves them: the accelerations and forces alone.
const Eigen::VectorXd& nonLinearEffectsFromKinematics(const Model& model, Workspace& ws,
                                                      const Eigen::Ref<const Eigen::VectorXd>& qd);

}  // namespace gaitopt
