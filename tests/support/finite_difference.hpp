// Central finite differences, the independent twin every exact derivative is checked against.
#pragma once

#include <Eigen/Core>
#include <functional>

namespace gaitopt::testing {

// Jacobian (m x n) of f at x by central differences with step h (error O(h^2)).
inline Eigen::MatrixXd centralDifference(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
    double h = 1e-6) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  Eigen::VectorXd xp = x;
  for (int i = 0; i < x.size(); ++i) {
    xp(i) = x(i) + h;
    const Eigen::VectorXd fp = f(xp);
    xp(i) = x(i) - h;
    const Eigen::VectorXd fm = f(xp);
    xp(i) = x(i);
    J.col(i) = (fp - fm) / (2.0 * h);
  }
  return J;
}

// Largest entry of |a - reference| relative to the largest entry of |reference|, with a floor
// of 1 (in the matrix's own units) so that matrices of near-zero entries are compared absolutely.
inline double relativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& reference) {
  return (a - reference).cwiseAbs().maxCoeff() / std::max(1.0, reference.cwiseAbs().maxCoeff());
}

}  // namespace gaitopt::testing
