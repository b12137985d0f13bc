// Forward-mode automatic differentiation for the exact derivatives of the dynamics.
//
// The recursive algorithms are templates on the scalar; instantiated with Dual they carry
// kDualDirections directional derivatives along with every value. Derivatives with respect
// to more inputs are taken in chunks of kDualDirections (chunked forward mode): exact to
// rounding, no finite differences, and no heap allocation (the derivative vector is fixed-size).
#pragma once

#include <cmath>
#include <unsupported/Eigen/AutoDiff>

namespace gaitopt {

inline constexpr int kDualDirections = 8;
using DualDerivatives = Eigen::Matrix<double, kDualDirections, 1>;
using Dual = Eigen::AutoDiffScalar<DualDerivatives>;

// A dual number with value v and no derivative.
inline Dual constantDual(double v) { return Dual(v, DualDerivatives::Zero()); }

namespace spatial {
// sin and cos of a dual number from one libm call on its value.
inline void sinCos(const Dual& q, Dual& s, Dual& c) {
  double sv, cv;
  ::sincos(q.value(), &sv, &cv);
  s = Dual(sv, cv * q.derivatives());
  c = Dual(cv, -sv * q.derivatives());
}
}  // namespace spatial

}  // namespace gaitopt
