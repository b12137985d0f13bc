// Spatial (6D) algebra for rigid-body dynamics, templated on the scalar so the same recursive
// algorithms run on doubles and on forward-mode dual numbers (core/math/autodiff.hpp).
//
// Conventions, used throughout core/ (Featherstone's, in Pinocchio's aMb notation):
//  - A motion vector is (angular w, linear v) [rad/s, m/s] or its time derivative; a force
//    vector is (moment n, force f) [N m, N]. Both are expressed in, and taken about the origin
//    of, one frame named in the variable (v_B: body frame B).
//  - Placement aMb: the pose of frame b in frame a, R = rotation of b's axes in a, p = position
//    of b's origin in a [m]. act(aMb, x_b) re-expresses x from frame b in frame a.
//  - This header knows nothing of Model or Workspace.
//  - The transforms the recursive passes call per body are always inlined: GCC left them out of
//    line in forwardPass and rneaPass, where the calls cost more than their arithmetic (the
//    bias pass 554 -> 435 ns on the five-link model, docs/performance.md).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "core/math/autodiff.hpp"

namespace gaitopt::spatial {

template <typename S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <typename S>
using Mat3 = Eigen::Matrix<S, 3, 3>;

// Scalar of an expression mixing SA and SB (double with a dual number gives the dual number).
template <typename SA, typename SB>
using Promote = typename Eigen::ScalarBinaryOpTraits<SA, SB>::ReturnType;

template <typename S>
struct Motion {
  Vec3<S> w;  // angular part
  Vec3<S> v;  // linear part, of the point at the frame origin
  static Motion Zero() { return {Vec3<S>::Zero(), Vec3<S>::Zero()}; }
};

template <typename S>
struct Force {
  Vec3<S> n;  // moment about the frame origin
  Vec3<S> f;  // force
  static Force Zero() { return {Vec3<S>::Zero(), Vec3<S>::Zero()}; }
};

template <typename S>
struct Placement {
  Mat3<S> R;  // axes of b in a
  Vec3<S> p;  // origin of b in a [m]
  static Placement Identity() { return {Mat3<S>::Identity(), Vec3<S>::Zero()}; }
};

// Rigid-body inertia about the origin of the frame it is expressed in: mass m [kg], first
// moment h = m c [kg m] with c the centre of mass, rotational inertia I about the origin
// [kg m^2]. Ten parameters instead of a 6x6 matrix: cheaper to apply and to transform.
struct Inertia {
  double m = 0.0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();

  // From mass, centre of mass c and rotational inertia I_c about the centre of mass.
  static Inertia FromMassComInertia(double m, const Eigen::Vector3d& c,
                                    const Eigen::Matrix3d& I_c) {
    return {m, m * c,
            I_c + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose())};
  }
  Eigen::Vector3d com() const { return m > 0.0 ? Eigen::Vector3d(h / m) : Eigen::Vector3d::Zero(); }
  // Rotational inertia about the centre of mass.
  Eigen::Matrix3d inertiaAboutCom() const {
    const Eigen::Vector3d c = com();
    return I - m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  }
  Inertia& operator+=(const Inertia& o) {
    m += o.m;
    h += o.h;
    I += o.I;
    return *this;
  }
};

// aMb * bMc = aMc.
template <typename SA, typename SB>
[[gnu::always_inline]] inline Placement<Promote<SA, SB>> compose(const Placement<SA>& aMb,
                                                                 const Placement<SB>& bMc) {
  return {aMb.R * bMc.R, aMb.p + aMb.R * bMc.p};
}

// Motion in b re-expressed in a.
template <typename SX, typename SV>
Motion<Promote<SX, SV>> act(const Placement<SX>& aMb, const Motion<SV>& m_b) {
  using S = Promote<SX, SV>;
  const Vec3<S> w = aMb.R * m_b.w;
  return {w, aMb.R * m_b.v + aMb.p.cross(w)};
}

// Motion in a re-expressed in b.
template <typename SX, typename SV>
[[gnu::always_inline]] inline Motion<Promote<SX, SV>> actInv(const Placement<SX>& aMb,
                                                             const Motion<SV>& m_a) {
  return {aMb.R.transpose() * m_a.w, aMb.R.transpose() * (m_a.v - aMb.p.cross(m_a.w))};
}

// Force in b re-expressed in a.
template <typename SX, typename SF>
Force<Promote<SX, SF>> act(const Placement<SX>& aMb, const Force<SF>& f_b) {
  using S = Promote<SX, SF>;
  const Vec3<S> f = aMb.R * f_b.f;
  return {aMb.R * f_b.n + aMb.p.cross(f), f};
}

// Force in a re-expressed in b.
template <typename SX, typename SF>
Force<Promote<SX, SF>> actInv(const Placement<SX>& aMb, const Force<SF>& f_a) {
  return {aMb.R.transpose() * (f_a.n - aMb.p.cross(f_a.f)), aMb.R.transpose() * f_a.f};
}

// Skew-symmetric matrix [v]x with [v]x w = v x w.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

// The same transforms for a pure translation aMb = (I, p), without rotation products (the
// virtual translations of a floating base).
template <typename S>
Motion<S> actInvTranslation(const Vec3<S>& p, const Motion<S>& m_a) {
  return {m_a.w, m_a.v - p.cross(m_a.w)};
}
template <typename S>
Force<S> actTranslation(const Vec3<S>& p, const Force<S>& f_b) {
  return {f_b.n + p.cross(f_b.f), f_b.f};
}
// The inertia's shift by p of its first moment h and mass m:
// [h]x[p]x + [p]x[h]x + m [p]x[p]x = p h^T + h p^T - 2 (h . p) 1 + m (p p^T - |p|^2 1),
// from [a]x[b]x = b a^T - (a . b) 1: outer products instead of 3x3 matrix products.
inline Eigen::Matrix3d inertiaShift(const Eigen::Vector3d& p, const Eigen::Vector3d& h, double m) {
  Eigen::Matrix3d S = p * (h + 0.5 * m * p).transpose();
  S += S.transpose().eval();
  S.diagonal().array() -= 2.0 * h.dot(p) + m * p.squaredNorm();
  return S;
}
inline Inertia actTranslation(const Eigen::Vector3d& p, const Inertia& I_b) {
  return {I_b.m, I_b.h + I_b.m * p, I_b.I - inertiaShift(p, I_b.h, I_b.m)};
}

// Spatial cross product of motions, m1 x m2.
template <typename S>
[[gnu::always_inline]] inline Motion<S> cross(const Motion<S>& m1, const Motion<S>& m2) {
  return {m1.w.cross(m2.w), m1.w.cross(m2.v) + m1.v.cross(m2.w)};
}

// Spatial cross product of a motion with a force, m x* f.
template <typename S>
Force<S> crossForce(const Motion<S>& m, const Force<S>& f) {
  return {m.w.cross(f.n) + m.v.cross(f.f), m.w.cross(f.f)};
}

// The power of force f on motion m (both in the same frame; the same in any frame).
template <typename S>
S power(const Motion<S>& m, const Force<S>& f) {
  return m.w.dot(f.n) + m.v.dot(f.f);
}

// Momentum (or inertial force) I * m of a body moving with m, about the same frame's origin.
template <typename S>
[[gnu::always_inline]] inline Force<S> apply(const Inertia& I, const Motion<S>& m) {
  return {I.I * m.w + I.h.cross(m.v), I.m * m.v - I.h.cross(m.w)};
}

// Inertia given in frame b, re-expressed in frame a (about a's origin). With r_a = R r_b + p
// for every mass element: I_a = R I_b R^T - [Rh]x[p]x - [p]x[Rh]x - m [p]x[p]x, no division.
inline Inertia act(const Placement<double>& aMb, const Inertia& I_b) {
  const Eigen::Vector3d Rh = aMb.R * I_b.h;
  Inertia I_a;
  I_a.m = I_b.m;
  I_a.h = Rh + I_b.m * aMb.p;
  I_a.I.noalias() = aMb.R * I_b.I * aMb.R.transpose();
  I_a.I -= inertiaShift(aMb.p, Rh, I_b.m);
  return I_a;
}

// sin q and cos q together (one libm call for doubles).
inline void sinCos(double q, double& s, double& c) { ::sincos(q, &s, &c); }

// Rotation by angle q [rad] about the principal axis k (0 x, 1 y, 2 z) pointing along sign(a(k)).
template <typename S>
Mat3<S> principalRotation(int k, const Eigen::Vector3d& a, const S& q) {
  S s, c;
  sinCos(q, s, c);
  if (a(k) < 0.0) s = -s;
  Mat3<S> R = Mat3<S>::Identity();
  const int i = (k + 1) % 3;
  const int j = (k + 2) % 3;
  R(i, i) = c;
  R(j, j) = c;
  R(j, i) = s;
  R(i, j) = -s;
  return R;
}

// Rotation by angle q [rad] about the unit axis a.
template <typename S>
Mat3<S> axisRotation(const Eigen::Vector3d& a, const S& q) {
  S s, c;
  sinCos(q, s, c);
  const S t = S(1.0) - c;
  Mat3<S> R;
  R(0, 0) = t * a.x() * a.x() + c;
  R(0, 1) = t * a.x() * a.y() - s * a.z();
  R(0, 2) = t * a.x() * a.z() + s * a.y();
  R(1, 0) = t * a.x() * a.y() + s * a.z();
  R(1, 1) = t * a.y() * a.y() + c;
  R(1, 2) = t * a.y() * a.z() - s * a.x();
  R(2, 0) = t * a.x() * a.z() - s * a.y();
  R(2, 1) = t * a.y() * a.z() + s * a.x();
  R(2, 2) = t * a.z() * a.z() + c;
  return R;
}

}  // namespace gaitopt::spatial
