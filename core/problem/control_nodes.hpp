// The controls of the Bolza problem (eq. 17): per phase, piecewise linear on M >= 2 uniform
// nodes tau_k = k / (M - 1) of the reflected time; the (M x 2N) matrix V holds node k in row
// k, columns v = (n_s, n_f) [N m]. Every integration of the step (the adjoint's, the
// sampler's) and every resampling reads them through these functions.
#pragma once

#include <Eigen/Core>
#include <algorithm>

namespace gaitopt {

// Where tau falls: the interval [tau_k, tau_k+1] and the weight w of node k + 1 (1 - w of
// node k); tau is clamped to [0, 1].
struct ControlInterval {
  int k = 0;
  double w = 0.0;
};

inline ControlInterval controlInterval(int nodes, double tau) {
  const double s = std::clamp(tau, 0.0, 1.0) * (nodes - 1);
  const int k = std::min(static_cast<int>(s), nodes - 2);
  return {k, s - k};
}

// v(tau) (2N) into `v` (sized by the caller: no allocation); returns the interval.
inline ControlInterval interpolateControls(const Eigen::MatrixXd& V, double tau,
                                           Eigen::VectorXd& v) {
  const ControlInterval c = controlInterval(static_cast<int>(V.rows()), tau);
  v = (1.0 - c.w) * V.row(c.k).transpose() + c.w * V.row(c.k + 1).transpose();
  return c;
}

// The controls of `V` (any number of rows >= 2) at `nodes` >= 2 uniform nodes: a previous
// result warm-starts a job with another M.
Eigen::MatrixXd resampleControls(const Eigen::MatrixXd& V, int nodes);

// The mass matrix of the hat functions (M x M): int h_i h_j dtau, exact for piecewise linear
// controls (the torque-squared regularisation's quadratic form).
Eigen::MatrixXd hatMassMatrix(int nodes);

}  // namespace gaitopt
