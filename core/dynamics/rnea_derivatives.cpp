#include "core/dynamics/rnea_derivatives.hpp"

#include <cassert>

#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/rnea.hpp"

namespace gaitopt {
namespace {

// Spatial algebra on 6-vectors in world axes: motions (angular, linear), forces (moment,
// force), as in core/math/spatial.hpp.
Vector6d crossMotion(const Vector6d& m1, const Vector6d& m2) {
  Vector6d out;
  out.head<3>() = m1.head<3>().cross(m2.head<3>());
  out.tail<3>() = m1.head<3>().cross(m2.tail<3>()) + m1.tail<3>().cross(m2.head<3>());
  return out;
}

Vector6d crossForce(const Vector6d& m, const Vector6d& f) {
  Vector6d out;
  out.head<3>() = m.head<3>().cross(f.head<3>()) + m.tail<3>().cross(f.tail<3>());
  out.tail<3>() = m.head<3>().cross(f.tail<3>());
  return out;
}

// The 6x6 matrix of an inertia about the world origin: (n, f) = I (w, v).
Matrix6d inertiaMatrix(const spatial::Inertia& I) {
  Matrix6d M;
  const Eigen::Matrix3d H = spatial::skew(I.h);
  M.topLeftCorner<3, 3>() = I.I;
  M.topRightCorner<3, 3>() = H;
  M.bottomLeftCorner<3, 3>() = -H;
  M.bottomRightCorner<3, 3>() = I.m * Eigen::Matrix3d::Identity();
  return M;
}

// M (v x) for the motion cross-product matrix of v: column blocks of M times [w]x and [u]x.
Matrix6d timesMotionCross(const Matrix6d& M, const Vector6d& v) {
  const Eigen::Matrix3d W = spatial::skew(v.head<3>());
  const Eigen::Matrix3d U = spatial::skew(v.tail<3>());
  Matrix6d out;
  out.leftCols<3>() = M.leftCols<3>() * W + M.rightCols<3>() * U;
  out.rightCols<3>() = M.rightCols<3>() * W;
  return out;
}

// The part of the contact force's derivative along the joint twist with angular part w that a
// force turning with the subtree would not have: the contact force is fixed in the world.
Vector6d contactDeviation(const Eigen::Vector3d& p, const Eigen::Vector3d& f,
                          const Eigen::Vector3d& w) {
  const Eigen::Vector3d wf = w.cross(f);
  Vector6d out;
  out.head<3>() = p.cross(wf);
  out.tail<3>() = wf;
  return out;
}

}  // namespace

// Inverse dynamics in world axes: each joint's motion axis J_i, velocity v_i = v_parent +
// J_i qd_i, acceleration a_i = a_parent + J_i qdd_i + (v_i x J_i) qd_i, body force
// f_k = I_k a_k + v_k x* I_k v_k, and tau_i = J_i . F_i with F_i the sum of f_k over the subtree
// of i: no transforms in the sums, so the derivatives close in a few subtree sums (Carpentier
// and Mansard, RSS 2018, in this form for one-degree-of-freedom joints). For j an ancestor of
// (or equal to) k, d J_k / d q_j = J_j x J_k and d v_k / d q_j = J_j x (v_k - v_j); every term
// that would turn with the subtree cancels in J_i . F_i, which leaves (w_j = J_j x v_j,
// u_j = J_j x a_j - w_j x v_j)
//   j ancestor of or equal to i:  d tau_i / d q_j  = J_i . (-Ic_i u_j - w_j x* h_i - Yc_i w_j)
//                                 d tau_i / d qd_j = J_i . (Yc_i J_j - 2 Ic_i w_j + J_j x* h_i)
//   j descendant of i:            d tau_i / d q_j  = J_i . (J_j x* F_j + the first bracket at j)
//                                 d tau_i / d qd_j = J_i . (the second bracket at i = j),
// with Ic, h, Yc the subtree's inertia, momentum and sum of (v x*) I - I (v x).
const Eigen::MatrixXd& rneaDerivatives(const Model& model, Workspace& ws,
                                       const Eigen::Ref<const Eigen::VectorXd>& q,
                                       const Eigen::Ref<const Eigen::VectorXd>& qd,
                                       const Eigen::Ref<const Eigen::VectorXd>& qdd, int contact,
                                       const double* contact_force, unsigned flags) {
  assert(q.size() == model.nq && ws.nq == model.nq);  // documented sizes (debug builds)
  forwardPass<double>(model, ws.tree, q.data(), nullptr, nullptr, kWorldPlacements);
  return rneaDerivativesFromPlacements(model, ws, qd, qdd, contact, contact_force, flags);
}

const Eigen::MatrixXd& rneaDerivativesFromPlacements(const Model& model, Workspace& ws,
                                                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                                                     const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                                     int contact, const double* contact_force,
                                                     unsigned flags) {
  assert(qd.size() == model.nq && qdd.size() == model.nq &&
         ws.nq == model.nq);  // sizes of the documented arguments (debug builds)
  const int nq = model.nq;
  const int nb = static_cast<int>(model.bodies.size());
  const int base = model.baseBody();
  RneaDerivativeTerms& t = ws.rnea_terms;
  Vector6d root_a = Vector6d::Zero();
  if (flags & kGravityOffset) root_a.tail<3>() = -model.gravity_W;
  for (int i = 0; i < nb; ++i) {
    const Body& body = model.bodies[i];
    const spatial::Placement<double>& X = ws.tree.worldMbody[i];
    const int c = body.coordinate;
    const Eigen::Vector3d axis = X.R * body.axis_B;
    const bool revolute = body.joint_type == JointType::kRevolute;
    t.J[i].head<3>() = revolute ? axis : Eigen::Vector3d::Zero();
    t.J[i].tail<3>() = revolute ? X.p.cross(axis) : axis;
    const Vector6d& J = t.J[i];
    t.v[i] = (body.parent < 0 ? Vector6d::Zero() : t.v[body.parent]) + J * qd(c);
    t.a[i] =
        (body.parent < 0 ? root_a : t.a[body.parent]) + J * qdd(c) + crossMotion(t.v[i], J) * qd(c);
    t.carries_contact[i] = 0;
    if (i < base) {  // a massless virtual base body: its inertia terms are zero
      t.Ic[i].setZero();
      t.h[i].setZero();
      t.F[i].setZero();
      t.Yc[i].setZero();
      continue;
    }
    t.Ic[i] = inertiaMatrix(spatial::act(X, body.inertia_B));
    t.h[i].noalias() = t.Ic[i] * t.v[i];
    t.F[i].noalias() = t.Ic[i] * t.a[i];
    t.F[i] += crossForce(t.v[i], t.h[i]);
    // (v x*) I - I (v x) = -(M + M^T) with M = I (v x), since (v x*) = -(v x)^T.
    const Matrix6d M = timesMotionCross(t.Ic[i], t.v[i]);
    t.Yc[i] = -(M + M.transpose());
  }
  Eigen::Vector3d p_c = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_c = Eigen::Vector3d::Zero();
  if (contact >= 0) {
    // The ground pushes on the robot: its force, fixed in the world, is taken off the body's.
    const ContactPoint& cp = model.contacts[contact];
    const spatial::Placement<double>& X = ws.tree.worldMbody[cp.body];
    p_c = X.R * cp.point_B + X.p;
    for (int r = 0; r < model.contact_dim(); ++r) f_c(model.contactAxis(r)) = contact_force[r];
    t.F[cp.body].head<3>() -= p_c.cross(f_c);
    t.F[cp.body].tail<3>() -= f_c;
    for (int k = cp.body; k >= 0; k = model.bodies[k].parent) t.carries_contact[k] = 1;
  }
  for (int i = nb - 1; i >= 0; --i) {
    const int parent = model.bodies[i].parent;
    if (parent < 0) continue;
    t.Ic[parent] += t.Ic[i];
    t.Yc[parent] += t.Yc[i];
    t.h[parent] += t.h[i];
    t.F[parent] += t.F[i];
  }
  for (int i = 0; i < nb; ++i) {
    const Vector6d& J = t.J[i];
    t.A[i].noalias() = t.Ic[i] * J;
    t.B[i].noalias() = t.Yc[i] * J;  // Yc is symmetric
    t.g[i] = crossForce(J, t.h[i]);
    t.w[i] = crossMotion(J, t.v[i]);
    t.u[i] = crossMotion(J, t.a[i]) - crossMotion(t.w[i], t.v[i]);
    Vector6d D = -(t.Ic[i] * t.u[i]) - crossForce(t.w[i], t.h[i]) - t.Yc[i] * t.w[i];
    if (t.carries_contact[i]) D += contactDeviation(p_c, f_c, J.head<3>());
    t.P[i] = crossForce(J, t.F[i]) + D;
    t.Q[i] = t.B[i] + t.g[i];
    t.Q[i].noalias() -= 2.0 * (t.Ic[i] * t.w[i]);
  }

  Eigen::MatrixXd& d = ws.dtau_dstate;
  d.setZero();
  for (int i = 0; i < nb; ++i) {
    const int ci = model.bodies[i].coordinate;
    // Row i's terms as locals: d's stores could alias the arrays, so they would be read again
    // for every ancestor.
    const Vector6d A = t.A[i], E = t.g[i] - t.B[i], P = t.P[i], Q = t.Q[i], Ji = t.J[i];
    const bool contact_row = t.carries_contact[i] != 0;
    for (int j = i; j >= 0; j = model.bodies[j].parent) {
      const int cj = model.bodies[j].coordinate;
      double dq = E.dot(t.w[j]) - A.dot(t.u[j]);
      if (contact_row) dq += Ji.dot(contactDeviation(p_c, f_c, t.J[j].head<3>()));
      d(ci, cj) = dq;
      d(ci, nq + cj) = -E.dot(t.J[j]) - 2.0 * A.dot(t.w[j]);
      if (j == i) continue;
      d(cj, ci) = t.J[j].dot(P);
      d(cj, nq + ci) = t.J[j].dot(Q);
    }
  }
  return d;
}

void contactMotionDerivatives(const Model& model, Workspace& ws, int contact) {
  const int nq = model.nq;
  const RneaDerivativeTerms& t = ws.rnea_terms;
  const ContactPoint& cp = model.contacts[contact];
  const int b = cp.body;
  const spatial::Placement<double>& X = ws.tree.worldMbody[b];
  const Eigen::Vector3d p = X.R * cp.point_B + X.p;
  const Vector6d& vb = t.v[b];
  const Vector6d& ab = t.a[b];
  const Eigen::Vector3d omega = vb.head<3>();
  const Eigen::Vector3d alpha = ab.head<3>();
  // The point's velocity v + w x p and classical acceleration a + alpha x p + w x v_p, from the
  // spatial velocity (w, v) and acceleration (alpha, a) at the world origin.
  const Eigen::Vector3d v_p = vb.tail<3>() + omega.cross(p);
  ws.dvc_dstate.setZero();
  ws.dac_dstate.setZero();
  for (int j = b; j >= 0; j = model.bodies[j].parent) {
    const int cj = model.bodies[j].coordinate;
    const Vector6d& J = t.J[j];
    const Eigen::Vector3d dp = J.head<3>().cross(p) + J.tail<3>();  // d p / d q_j
    // w.r.t. q_j: the body's velocity and acceleration as in rneaDerivatives.
    const Vector6d dv = crossMotion(J, vb - t.v[j]);
    const Vector6d da = crossMotion(J, ab - t.a[j]) - crossMotion(t.w[j], vb - t.v[j]);
    const Eigen::Vector3d dv_p = dv.tail<3>() + dv.head<3>().cross(p) + omega.cross(dp);
    const Eigen::Vector3d da_p = da.tail<3>() + da.head<3>().cross(p) + alpha.cross(dp) +
                                 dv.head<3>().cross(v_p) + omega.cross(dv_p);
    // w.r.t. qd_j: d v / d qd_j = J, d a / d qd_j = J x v - 2 J_j x v_j.
    const Vector6d da_rate = crossMotion(J, vb) - 2.0 * t.w[j];
    const Eigen::Vector3d da_p_rate =
        da_rate.tail<3>() + da_rate.head<3>().cross(p) + J.head<3>().cross(v_p) + omega.cross(dp);
    for (int r = 0; r < ws.nc; ++r) {
      const int k = model.contactAxis(r);
      ws.dvc_dstate(r, cj) = dv_p(k);
      ws.dvc_dstate(r, nq + cj) = dp(k);
      ws.dac_dstate(r, cj) = da_p(k);
      ws.dac_dstate(r, nq + cj) = da_p_rate(k);
    }
  }
}

const Eigen::MatrixXd& rneaDerivativesAD(const Model& model, Workspace& ws,
                                         const Eigen::Ref<const Eigen::VectorXd>& q,
                                         const Eigen::Ref<const Eigen::VectorXd>& qd,
                                         const Eigen::Ref<const Eigen::VectorXd>& qdd, int contact,
                                         const double* contact_force, unsigned flags) {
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
                   flags & kGravityOffset, contact, force_ad);
    for (int i = 0; i < nq; ++i) {
      ws.dtau_dstate.row(i).segment(start, count) =
          ws.tree_ad.tau(i).derivatives().head(count).transpose();
    }
  }
  return ws.dtau_dstate;
}

}  // namespace gaitopt
