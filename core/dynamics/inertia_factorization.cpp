#include "core/dynamics/inertia_factorization.hpp"

#include <algorithm>
#include <limits>

namespace gaitopt {

bool factorInertiaMatrix(const Model& model, Workspace& ws) {
  Eigen::MatrixXd& F = ws.H_ltdl;
  F = ws.H;
  const int nb = static_cast<int>(model.bodies.size());
  double d_min = std::numeric_limits<double>::infinity(), d_max = 0.0;
  // Leaves first: every body comes after its parent in Model::bodies.
  for (int k = nb - 1; k >= 0; --k) {
    const int ck = model.bodies[k].coordinate;
    const double dk = F(ck, ck);
    if (!(dk > 0.0)) return false;
    d_min = std::min(d_min, dk);
    d_max = std::max(d_max, dk);
    for (int i = model.bodies[k].parent; i >= 0; i = model.bodies[i].parent) {
      const int ci = model.bodies[i].coordinate;
      const double a = F(ck, ci) / dk;
      for (int j = i; j >= 0; j = model.bodies[j].parent) {
        const int cj = model.bodies[j].coordinate;
        F(ci, cj) -= F(ck, cj) * a;
      }
      F(ck, ci) = a;
    }
  }
  return d_min > 1e-12 * d_max;
}

namespace {

template <typename Matrix>
void solveInertiaIn(const Model& model, const Workspace& ws, Matrix& b) {
  const Eigen::MatrixXd& F = ws.H_ltdl;
  const int nb = static_cast<int>(model.bodies.size());
  // L^T z = b, leaves first.
  for (int k = nb - 1; k >= 0; --k) {
    const int ck = model.bodies[k].coordinate;
    for (int i = model.bodies[k].parent; i >= 0; i = model.bodies[i].parent) {
      b.row(model.bodies[i].coordinate) -= F(ck, model.bodies[i].coordinate) * b.row(ck);
    }
  }
  for (int k = 0; k < nb; ++k) {
    const int ck = model.bodies[k].coordinate;
    b.row(ck) /= F(ck, ck);
  }
  // L x = D^-1 z, root first.
  for (int k = 0; k < nb; ++k) {
    const int ck = model.bodies[k].coordinate;
    for (int i = model.bodies[k].parent; i >= 0; i = model.bodies[i].parent) {
      b.row(ck) -= F(ck, model.bodies[i].coordinate) * b.row(model.bodies[i].coordinate);
    }
  }
}

}  // namespace

void solveInertia(const Model& model, const Workspace& ws, Eigen::Ref<Eigen::MatrixXd> b) {
  solveInertiaIn(model, ws, b);
}

void solveInertiaRows(const Model& model, const Workspace& ws, Eigen::Ref<RowMatrixXd> b) {
  solveInertiaIn(model, ws, b);
}

}  // namespace gaitopt
