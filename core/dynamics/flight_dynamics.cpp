#include "core/dynamics/flight_dynamics.hpp"

#include <cassert>

#include "core/dynamics/crba.hpp"
#include "core/dynamics/inertia_factorization.hpp"
#include "core/dynamics/rnea.hpp"
#include "core/dynamics/rnea_derivatives.hpp"

namespace gaitopt {

FlightDynamics::FlightDynamics(const Model& model)
    : xdd(Eigen::VectorXd::Zero(model.nq)),
      dxdd_dx(Eigen::MatrixXd::Zero(model.nq, model.nq)),
      dxdd_dxd(Eigen::MatrixXd::Zero(model.nq, model.nq)),
      dxdd_dn(Eigen::MatrixXd::Zero(model.nq, model.n_actuated)) {}

bool flightForwardDynamics(const Model& model, Workspace& ws,
                           const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& xd,
                           const Eigen::Ref<const Eigen::VectorXd>& n, FlightDynamics& out) {
  assert(x.size() == model.nq && xd.size() == model.nq && n.size() == model.n_actuated &&
         ws.nq == model.nq);  // sizes of the documented arguments (debug builds)
  nonLinearEffects(model, ws, x, xd);
  crbaFromPlacements(model, ws);
  const bool inertia_ok = factorInertiaMatrix(model, ws);
  out.xdd = -ws.bias;
  out.xdd.head(model.n_actuated) += n;
  if (!inertia_ok) return false;
  solveInertia(model, ws, out.xdd);
  return out.xdd.allFinite();
}

bool flightForwardDynamicsDerivatives(const Model& model, Workspace& ws,
                                      const Eigen::Ref<const Eigen::VectorXd>& x,
                                      const Eigen::Ref<const Eigen::VectorXd>& xd,
                                      const Eigen::Ref<const Eigen::VectorXd>& n,
                                      FlightDynamics& out) {
  const int nq = model.nq;
  if (!flightForwardDynamics(model, ws, x, xd, n, out)) return false;
  // The forward dynamics left the world placements at x in ws.tree.
  rneaDerivativesFromPlacements(model, ws, xd, out.xdd);
  // One solve for every right-hand side: -d tau / d(x, xd), then the torques' [I; 0].
  const int na = model.n_actuated;
  RowMatrixXd& rhs = ws.rows_q;
  rhs.leftCols(2 * nq) = -ws.dtau_dstate;
  rhs.rightCols(na).setZero();
  rhs.topRightCorner(na, na).setIdentity();
  solveInertiaRows(model, ws, rhs);
  out.dxdd_dx = rhs.leftCols(nq);
  out.dxdd_dxd = rhs.middleCols(nq, nq);
  out.dxdd_dn = rhs.rightCols(na);
  return out.dxdd_dx.allFinite() && out.dxdd_dxd.allFinite();
}

}  // namespace gaitopt
