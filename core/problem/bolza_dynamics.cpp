#include "core/problem/bolza_dynamics.hpp"

#include "core/problem/running_cost.hpp"

namespace gaitopt {

bool phaseDynamics(const GaitProblem& p, ProblemWorkspace& ws,
                   const Eigen::Ref<const Eigen::VectorXd>& z,
                   const Eigen::Ref<const Eigen::VectorXd>& v, bool derivatives, Phases phases) {
  const Model& model = *p.model;
  const int na = model.n_actuated;
  if (covers(phases, Phases::kSupport)) {
    const auto xs = z.segment(p.xs(), p.ns);
    const auto xsd = z.segment(p.xsd(), p.ns);
    const auto u_s = v.head(na);
    if (!(derivatives
              ? supportHybridDynamicsDerivatives(model, ws.dynamics, p.stance, xs, xsd, u_s,
                                                 ws.support)
              : supportHybridDynamics(model, ws.dynamics, p.stance, xs, xsd, u_s, ws.support)))
      return false;
  }
  if (covers(phases, Phases::kFlight)) {
    const auto xf = z.segment(p.xf(), p.nq);
    const auto xfd = z.segment(p.xfd(), p.nq);
    const auto u_f = v.tail(na);
    if (!(derivatives ? flightHybridDynamicsDerivatives(model, ws.dynamics, xf, xfd, u_f, ws.flight)
                      : flightHybridDynamics(model, ws.dynamics, xf, xfd, u_f, ws.flight)))
      return false;
  }
  return true;
}

bool bolzaDynamics(const GaitProblem& p, ProblemWorkspace& ws,
                   const Eigen::Ref<const Eigen::VectorXd>& z,
                   const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> f,
                   Eigen::MatrixXd* df_dz, Eigen::MatrixXd* df_dv, Phases phases) {
  const int na = p.model->n_actuated;
  const int ns = p.ns;
  const int nq = p.nq;
  const double alpha = z(p.alpha());
  const double Ts = alpha * p.period;          // support time scale, eq. 14
  const double Tf = (alpha - 1.0) * p.period;  // flight time scale (backward), eq. 15
  const bool support = covers(phases, Phases::kSupport);
  const bool flight = covers(phases, Phases::kFlight);
  const auto xsd = z.segment(p.xsd(), ns);
  const auto xfd = z.segment(p.xfd(), nq);
  if (!phaseDynamics(p, ws, z, v, df_dz != nullptr || df_dv != nullptr, phases)) return false;
  f.setZero();  // eq. 16 for alpha, and the rows of a phase left out
  if (support) {
    f.segment(p.xs(), ns) = Ts * xsd;
    f.segment(p.xsd(), ns) = Ts * ws.support.xdd.head(ns);
  }
  if (flight) {
    f.segment(p.xf(), nq) = Tf * xfd;
    f.segment(p.xfd(), nq) = Tf * ws.flight.xdd;
  }
  if (df_dz != nullptr) {
    // eq. 35
    Eigen::MatrixXd& A = *df_dz;
    A.setZero();
    if (support) {
      A.block(p.xs(), p.xsd(), ns, ns).diagonal().setConstant(Ts);
      A.block(p.xsd(), p.xs(), ns, ns) = Ts * ws.support.dxdd_dxs;
      A.block(p.xsd(), p.xsd(), ns, ns) = Ts * ws.support.dxdd_dxsd;
      A.col(p.alpha()).segment(p.xs(), ns) = p.period * xsd;
      A.col(p.alpha()).segment(p.xsd(), ns) = p.period * ws.support.xdd.head(ns);
    }
    if (flight) {
      A.block(p.xf(), p.xfd(), nq, nq).diagonal().setConstant(Tf);
      A.block(p.xfd(), p.xf(), nq, nq) = Tf * ws.flight.dxdd_dx;
      A.block(p.xfd(), p.xfd(), nq, nq) = Tf * ws.flight.dxdd_dxd;
      A.col(p.alpha()).segment(p.xf(), nq) = p.period * xfd;
      A.col(p.alpha()).segment(p.xfd(), nq) = p.period * ws.flight.xdd;
    }
  }
  if (df_dv != nullptr) {
    // eq. 40, with the joint accelerations as controls
    Eigen::MatrixXd& B = *df_dv;
    B.setZero();
    if (support) B.block(p.xsd(), 0, ns, na) = Ts * ws.support.dxdd_du;
    if (flight) B.block(p.xfd(), na, nq, na) = Tf * ws.flight.dxdd_du;
  }
  return f.allFinite();
}

void chainThroughTorques(const GaitProblem& p, ProblemWorkspace& ws, Eigen::VectorXd* dz,
                         Eigen::VectorXd* dv, Phases phases) {
  const int na = p.model->n_actuated;
  if (covers(phases, Phases::kSupport)) {
    const auto gs = ws.torque_slope.head(na);
    if (dz != nullptr) {
      dz->segment(p.xs(), p.ns).noalias() += ws.support.dn_dxs.transpose() * gs;
      dz->segment(p.xsd(), p.ns).noalias() += ws.support.dn_dxsd.transpose() * gs;
    }
    if (dv != nullptr) dv->head(na).noalias() += ws.support.dn_du.transpose() * gs;
  }
  if (covers(phases, Phases::kFlight)) {
    const auto gf = ws.torque_slope.tail(na);
    if (dz != nullptr) {
      dz->segment(p.xf(), p.nq).noalias() += ws.flight.dn_dx.transpose() * gf;
      dz->segment(p.xfd(), p.nq).noalias() += ws.flight.dn_dxd.transpose() * gf;
    }
    if (dv != nullptr) dv->tail(na).noalias() += ws.flight.dn_du.transpose() * gf;
  }
}

double netWorkIntegrand(const GaitProblem& p, ProblemWorkspace& ws,
                        const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::VectorXd* df0_dz,
                        Eigen::VectorXd* df0_dv, Phases phases) {
  return runningCost(p, CostOptions{CostType::kNetWork, 1.0}, ws, z, df0_dz, df0_dv, phases);
}

}  // namespace gaitopt
