#include "core/dynamics/rnea_derivatives.hpp"

#include <cassert>

#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/rnea.hpp"

namespace gaitopt {

const Eigen::MatrixXd& rneaDerivatives(const Model& model, Workspace& ws,
                                       const Eigen::Ref<const Eigen::VectorXd>& q,
                                       const Eigen::Ref<const Eigen::VectorXd>& qd,
                                       const Eigen::Ref<const Eigen::VectorXd>& qdd, int contact,
                                       const double* contact_force) {
  assert(q.size() == model.nq && qd.size() == model.nq && qdd.size() == model.nq &&
         ws.nq == model.nq);  // sizes of the documented arguments (debug builds)
  const int nq = model.nq;
  for (int i = 0; i < nq; ++i) ws.qdd_ad(i) = constantDual(qdd(i));
  Dual force_ad[3];
  for (int r = 0; r < ws.nc && contact >= 0; ++r) force_ad[r] = constantDual(contact_force[r]);

  // Directions 0 .. 2nq-1: first the coordinates, then the velocities.
  for (int start = 0; start < 2 * nq; start += kDualDirections) {
    for (int i = 0; i < nq; ++i) {
      ws.q_ad(i) = constantDual(q(i));
      ws.qd_ad(i) = constantDual(qd(i));
    }
    const int count = std::min(kDualDirections, 2 * nq - start);
    for (int k = 0; k < count; ++k) {
      const int d = start + k;
      Dual& seeded = d < nq ? ws.q_ad(d) : ws.qd_ad(d - nq);
      seeded.derivatives()(k) = 1.0;
    }
    rneaPass<Dual>(model, ws.tree_ad, ws.q_ad.data(), ws.qd_ad.data(), ws.qdd_ad.data(),
                   kGravityOffset, contact, force_ad);
    for (int i = 0; i < nq; ++i) {
      ws.dtau_dstate.row(i).segment(start, count) =
          ws.tree_ad.tau(i).derivatives().head(count).transpose();
    }
  }
  return ws.dtau_dstate;
}

}  // namespace gaitopt
