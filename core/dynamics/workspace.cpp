#include "core/dynamics/workspace.hpp"

namespace gaitopt {

template <typename S>
TreeData<S>::TreeData(const Model& model)
    : parentMbody(model.bodies.size(), spatial::Placement<S>::Identity()),
      worldMbody(model.bodies.size(), spatial::Placement<S>::Identity()),
      v(model.bodies.size(), spatial::Motion<S>::Zero()),
      a(model.bodies.size(), spatial::Motion<S>::Zero()),
      f(model.bodies.size(), spatial::Force<S>::Zero()),
      tau(VectorX<S>::Zero(model.nq)) {}

template struct TreeData<double>;
template struct TreeData<Dual>;

RneaDerivativeTerms::RneaDerivativeTerms(std::size_t bodies)
    : J(bodies, Vector6d::Zero()),
      v(bodies, Vector6d::Zero()),
      a(bodies, Vector6d::Zero()),
      F(bodies, Vector6d::Zero()),
      h(bodies, Vector6d::Zero()),
      Ic(bodies, Matrix6d::Zero()),
      Yc(bodies, Matrix6d::Zero()),
      A(bodies, Vector6d::Zero()),
      B(bodies, Vector6d::Zero()),
      g(bodies, Vector6d::Zero()),
      u(bodies, Vector6d::Zero()),
      w(bodies, Vector6d::Zero()),
      P(bodies, Vector6d::Zero()),
      Q(bodies, Vector6d::Zero()),
      carries_contact(bodies, 0) {}

Workspace::Workspace(const Model& model)
    : nq(model.nq),
      nc(model.contact_dim()),
      tree(model),
      tree_ad(model),
      q_ad(VectorX<Dual>::Zero(model.nq)),
      qd_ad(VectorX<Dual>::Zero(model.nq)),
      qdd_ad(VectorX<Dual>::Zero(model.nq)),
      composite(model.bodies.size()),
      H(Eigen::MatrixXd::Zero(nq, nq)),
      H_ltdl(Eigen::MatrixXd::Zero(nq, nq)),
      bias(Eigen::VectorXd::Zero(nq)),
      tau(Eigen::VectorXd::Zero(nq)),
      dtau_dstate(Eigen::MatrixXd::Zero(nq, 2 * nq)),
      rnea_terms(model.bodies.size()),
      zeros(Eigen::VectorXd::Zero(nq)),
      Jc(Eigen::MatrixXd::Zero(nc, nq)),
      Jc_dot(Eigen::MatrixXd::Zero(nc, nq)),
      dvc_dx(Eigen::MatrixXd::Zero(nc, nq)),
      dvc_dstate(Eigen::MatrixXd::Zero(nc, 2 * nq)),
      dac_dstate(Eigen::MatrixXd::Zero(nc, 2 * nq)),
      Hinv_JcT(Eigen::MatrixXd::Zero(nq, nc)),
      contact_gram(Eigen::MatrixXd::Zero(nc, nc)),
      gram_llt(nc),
      dres_dstate(Eigen::MatrixXd::Zero(nq, 2 * nq)),
      dcon_dstate(Eigen::MatrixXd::Zero(nc, 2 * nq)),
      mat_q(Eigen::MatrixXd::Zero(nq, 2 * nq)),
      mat_c(Eigen::MatrixXd::Zero(nc, 2 * nq)),
      rows_q(RowMatrixXd::Zero(nq, 2 * nq + model.n_actuated)),
      cols_c(Eigen::MatrixXd::Zero(nc, 2 * nq + model.n_actuated)) {}

}  // namespace gaitopt
