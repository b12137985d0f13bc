#include "core/problem/control_nodes.hpp"

#include <stdexcept>

namespace gaitopt {

Eigen::MatrixXd resampleControls(const Eigen::MatrixXd& V, int nodes) {
  if (V.rows() < 2 || nodes < 2) throw std::invalid_argument("resampleControls: at least 2 nodes");
  Eigen::MatrixXd out(nodes, V.cols());
  Eigen::VectorXd v(V.cols());
  for (int k = 0; k < nodes; ++k) {
    interpolateControls(V, static_cast<double>(k) / (nodes - 1), v);
    out.row(k) = v.transpose();
  }
  return out;
}

Eigen::MatrixXd hatMassMatrix(int nodes) {
  Eigen::MatrixXd mass = Eigen::MatrixXd::Zero(nodes, nodes);
  const double h = 1.0 / (nodes - 1);
  for (int k = 0; k + 1 < nodes; ++k) {
    mass(k, k) += h / 3.0;
    mass(k + 1, k + 1) += h / 3.0;
    mass(k, k + 1) += h / 6.0;
    mass(k + 1, k) += h / 6.0;
  }
  return mass;
}

}  // namespace gaitopt
