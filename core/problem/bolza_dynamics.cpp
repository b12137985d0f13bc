#include "core/problem/bolza_dynamics.hpp"

#include "core/problem/running_cost.hpp"

namespace gaitopt {

bool phaseDynamics(const GaitProblem& p, ProblemWorkspace& ws,
                   const Eigen::Ref<const Eigen::VectorXd>& z,
                   const Eigen::Ref<const Eigen::VectorXd>& v, bool derivatives) {
  const Model& model = *p.model;
  const int na = model.n_actuated;
  const auto xs = z.segment(p.xs(), p.ns);
  const auto xsd = z.segment(p.xsd(), p.ns);
  const auto xf = z.segment(p.xf(), p.nq);
  const auto xfd = z.segment(p.xfd(), p.nq);
  const auto u_s = v.head(na);
  const auto u_f = v.tail(na);
  return derivatives
             ? supportHybridDynamicsDerivatives(model, ws.dynamics, p.stance, xs, xsd, u_s,
                                                ws.support) &&
                   flightHybridDynamicsDerivatives(model, ws.dynamics, xf, xfd, u_f, ws.flight)
             : supportHybridDynamics(model, ws.dynamics, p.stance, xs, xsd, u_s, ws.support) &&
                   flightHybridDynamics(model, ws.dynamics, xf, xfd, u_f, ws.flight);
}

bool bolzaDynamics(const GaitProblem& p, ProblemWorkspace& ws,
                   const Eigen::Ref<const Eigen::VectorXd>& z,
                   const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> f,
                   Eigen::MatrixXd* df_dz, Eigen::MatrixXd* df_dv) {
  const int na = p.model->n_actuated;
  const int ns = p.ns;
  const int nq = p.nq;
  const double alpha = z(p.alpha());
  const double Ts = alpha * p.period;          // support time scale, eq. 14
  const double Tf = (alpha - 1.0) * p.period;  // flight time scale (backward), eq. 15
  const auto xsd = z.segment(p.xsd(), ns);
  const auto xfd = z.segment(p.xfd(), nq);
  if (!phaseDynamics(p, ws, z, v, df_dz != nullptr || df_dv != nullptr)) return false;
  const auto fs = ws.support.xdd.head(ns);
  const Eigen::VectorXd& ff = ws.flight.xdd;  // a reference: a copy would allocate per call
  f.segment(p.xs(), ns) = Ts * xsd;
  f.segment(p.xsd(), ns) = Ts * fs;
  f.segment(p.xf(), nq) = Tf * xfd;
  f.segment(p.xfd(), nq) = Tf * ff;
  f(p.alpha()) = 0.0;  // eq. 16
  if (df_dz != nullptr) {
    // eq. 35
    Eigen::MatrixXd& A = *df_dz;
    A.setZero();
    A.block(p.xs(), p.xsd(), ns, ns).diagonal().setConstant(Ts);
    A.block(p.xsd(), p.xs(), ns, ns) = Ts * ws.support.dxdd_dxs;
    A.block(p.xsd(), p.xsd(), ns, ns) = Ts * ws.support.dxdd_dxsd;
    A.block(p.xf(), p.xfd(), nq, nq).diagonal().setConstant(Tf);
    A.block(p.xfd(), p.xf(), nq, nq) = Tf * ws.flight.dxdd_dx;
    A.block(p.xfd(), p.xfd(), nq, nq) = Tf * ws.flight.dxdd_dxd;
    A.col(p.alpha()).segment(p.xs(), ns) = p.period * xsd;
    A.col(p.alpha()).segment(p.xsd(), ns) = p.period * fs;
    A.col(p.alpha()).segment(p.xf(), nq) = p.period * xfd;
    A.col(p.alpha()).segment(p.xfd(), nq) = p.period * ff;
  }
  if (df_dv != nullptr) {
    // eq. 40, with the joint accelerations as controls
    Eigen::MatrixXd& B = *df_dv;
    B.setZero();
    B.block(p.xsd(), 0, ns, na) = Ts * ws.support.dxdd_du;
    B.block(p.xfd(), na, nq, na) = Tf * ws.flight.dxdd_du;
  }
  return f.allFinite();
}

void chainThroughTorques(const GaitProblem& p, ProblemWorkspace& ws, Eigen::VectorXd* dz,
                         Eigen::VectorXd* dv) {
  const int na = p.model->n_actuated;
  const auto gs = ws.torque_slope.head(na);
  const auto gf = ws.torque_slope.tail(na);
  if (dz != nullptr) {
    dz->segment(p.xs(), p.ns).noalias() += ws.support.dn_dxs.transpose() * gs;
    dz->segment(p.xsd(), p.ns).noalias() += ws.support.dn_dxsd.transpose() * gs;
    dz->segment(p.xf(), p.nq).noalias() += ws.flight.dn_dx.transpose() * gf;
    dz->segment(p.xfd(), p.nq).noalias() += ws.flight.dn_dxd.transpose() * gf;
  }
  if (dv != nullptr) {
    dv->head(na).noalias() += ws.support.dn_du.transpose() * gs;
    dv->tail(na).noalias() += ws.flight.dn_du.transpose() * gf;
  }
}

double netWorkIntegrand(const GaitProblem& p, ProblemWorkspace& ws,
                        const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::VectorXd* df0_dz,
                        Eigen::VectorXd* df0_dv) {
  return runningCost(p, CostOptions{CostType::kNetWork, 1.0}, ws, z, df0_dz, df0_dv);
}

}  // namespace gaitopt
