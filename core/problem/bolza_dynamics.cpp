#include "core/problem/bolza_dynamics.hpp"

namespace gaitopt {

bool bolzaDynamics(const GaitProblem& p, ProblemWorkspace& ws,
                   const Eigen::Ref<const Eigen::VectorXd>& z,
                   const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> f,
                   Eigen::MatrixXd* df_dz, Eigen::MatrixXd* df_dv) {
  const Model& model = *p.model;
  const int na = model.n_actuated;
  const int ns = p.ns;
  const int nq = p.nq;
  const double alpha = z(p.alpha());
  const double Ts = alpha * p.period;          // support time scale, eq. 14
  const double Tf = (alpha - 1.0) * p.period;  // flight time scale (backward), eq. 15
  const auto xs = z.segment(p.xs(), ns);
  const auto xsd = z.segment(p.xsd(), ns);
  const auto xf = z.segment(p.xf(), nq);
  const auto xfd = z.segment(p.xfd(), nq);
  const auto n_s = v.head(na);
  const auto n_f = v.tail(na);

  const bool derivatives = df_dz != nullptr || df_dv != nullptr;
  const bool ok =
      derivatives
          ? supportForwardDynamicsDerivatives(model, ws.dynamics, p.stance, xs, xsd, n_s,
                                              ws.support) &&
                flightForwardDynamicsDerivatives(model, ws.dynamics, xf, xfd, n_f, ws.flight)
          : supportForwardDynamics(model, ws.dynamics, p.stance, xs, xsd, n_s, ws.support) &&
                flightForwardDynamics(model, ws.dynamics, xf, xfd, n_f, ws.flight);
  if (!ok) return false;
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
    // eq. 40
    Eigen::MatrixXd& B = *df_dv;
    B.setZero();
    B.block(p.xsd(), 0, ns, na) = Ts * ws.support.dxdd_dn;
    B.block(p.xfd(), na, nq, na) = Tf * ws.flight.dxdd_dn;
  }
  return f.allFinite();
}

double netWorkIntegrand(const GaitProblem& p, const Eigen::Ref<const Eigen::VectorXd>& z,
                        const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::VectorXd* df0_dz,
                        Eigen::VectorXd* df0_dv) {
  const int na = p.model->n_actuated;
  const double alpha = z(p.alpha());
  const double T = p.period;
  const auto thd_s = z.segment(p.xsd(), na);
  const auto thd_f = z.segment(p.xfd(), na);
  const auto n_s = v.head(na);
  const auto n_f = v.tail(na);
  const double power_s = thd_s.dot(n_s);
  const double power_f = thd_f.dot(n_f);
  if (df0_dz != nullptr) {
    // eq. 41
    df0_dz->setZero();
    df0_dz->segment(p.xsd(), na) = alpha * T * n_s;
    df0_dz->segment(p.xfd(), na) = (1.0 - alpha) * T * n_f;
    (*df0_dz)(p.alpha()) = T * (power_s - power_f);
  }
  if (df0_dv != nullptr) {
    // eq. 42
    df0_dv->head(na) = alpha * T * thd_s;
    df0_dv->tail(na) = (1.0 - alpha) * T * thd_f;
  }
  return T * (alpha * power_s + (1.0 - alpha) * power_f);
}

}  // namespace gaitopt
