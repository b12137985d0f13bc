// Per-thread scratch memory of the dynamics algorithms, sized once from a Model.
//
// Every algorithm in core/dynamics takes (const Model&, Workspace&, ...) and allocates nothing:
// all intermediate arrays are here. A Workspace belongs to one thread at a time; the Model it
// was made from may be shared by any number of threads.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <vector>

#include "core/math/autodiff.hpp"
#include "core/math/spatial.hpp"
#include "core/model/model.hpp"

namespace gaitopt {

template <typename S>
using VectorX = Eigen::Matrix<S, Eigen::Dynamic, 1>;

// State of every body of the tree after a recursive pass, in scalar S (double or Dual).
template <typename S>
struct TreeData {
  explicit TreeData(const Model& model);
  std::vector<spatial::Placement<S>> parentMbody;  // body in its parent body (world for roots)
  std::vector<spatial::Placement<S>> worldMbody;   // body in the world
  std::vector<spatial::Motion<S>> v;               // spatial velocity, body frame [rad/s, m/s]
  std::vector<spatial::Motion<S>> a;  // spatial acceleration, body frame; RNEA adds -gravity
  std::vector<spatial::Force<S>> f;   // RNEA: force transmitted by the body's joint, body frame
  VectorX<S> tau;                     // RNEA output, (nq) [N m or N]
};

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// Per-body scratch of the analytic inverse-dynamics derivatives (rnea_derivatives.hpp), in
// world axes about the world origin; motions (angular, linear), forces (moment, force).
struct RneaDerivativeTerms {
  explicit RneaDerivativeTerms(std::size_t bodies);
  std::vector<Vector6d> J;            // joint motion axis
  std::vector<Vector6d> v;            // spatial velocity
  std::vector<Vector6d> a;            // spatial acceleration, offset by -gravity
  std::vector<Vector6d> F;            // force through the joint: the subtree's inertial forces
  std::vector<Vector6d> h;            // the subtree's momentum
  std::vector<Matrix6d> Ic;           // the subtree's inertia
  std::vector<Matrix6d> Yc;           // the subtree's sum of (v x*) I - I (v x)
  std::vector<Vector6d> A, B, g;      // per row: Ic J, Yc J, J x* h
  std::vector<Vector6d> u, w;         // per column: J x a - w x v, J x v
  std::vector<Vector6d> P, Q;         // per column, for its ancestors' rows (w.r.t. x and xd)
  std::vector<char> carries_contact;  // the subtree holds the contact point
};

struct Workspace {
  explicit Workspace(const Model& model);

  int nq;
  int nc;  // rows of one contact constraint (Model::contact_dim)

  TreeData<double> tree;
  TreeData<Dual> tree_ad;
  VectorX<Dual> q_ad, qd_ad, qdd_ad;        // (nq) seeded inputs of the differentiated passes
  std::vector<spatial::Inertia> composite;  // CRBA: composite inertia of each subtree, body frame

  Eigen::MatrixXd H;            // inertia matrix (nq x nq) [kg, kg m, kg m^2]
  Eigen::MatrixXd H_ltdl;       // its tree-sparse L^T D L factors (inertia_factorization.hpp)
  Eigen::VectorXd bias;         // C xdot + g (nq)
  Eigen::VectorXd tau;          // inverse dynamics output (nq)
  Eigen::MatrixXd dtau_dstate;  // d tau / d(x, xd) (nq x 2 nq)
  RneaDerivativeTerms rnea_terms;
  Eigen::VectorXd zeros;       // (nq) of zeros
  Eigen::MatrixXd Jc;          // contact Jacobian (nc x nq), world axes
  Eigen::MatrixXd Jc_dot;      // its time derivative (nc x nq)
  Eigen::MatrixXd dvc_dx;      // d(contact velocity)/dx (nc x nq)
  Eigen::MatrixXd dvc_dstate;  // d(contact velocity)/d(x, xd) (nc x 2 nq)
  Eigen::MatrixXd dac_dstate;  // d(contact acceleration)/d(x, xd) at fixed xdd (nc x 2 nq)

  // Scratch of the constrained (support, impact) solves.
  Eigen::MatrixXd Hinv_JcT;              // H^-1 Jc^T (nq x nc)
  Eigen::MatrixXd contact_gram;          // Jc H^-1 Jc^T (nc x nc)
  Eigen::LLT<Eigen::MatrixXd> gram_llt;  // its Cholesky factor
  Eigen::MatrixXd dres_dstate;           // residual derivatives (nq x 2 nq)
  Eigen::MatrixXd dcon_dstate;           // constraint derivatives (nc x 2 nq)
  Eigen::MatrixXd mat_q;                 // solve scratch (nq x 2 nq)
  Eigen::MatrixXd mat_c;                 // solve scratch (nc x 2 nq)
  RowMatrixXd rows_q;      // solve scratch (nq x (2 nq + N)), row-major: many right-hand sides
  Eigen::MatrixXd cols_c;  // its contact rows (nc x (2 nq + N))
};

}  // namespace gaitopt
