#include "core/dynamics/inertia_factorization.hpp"

#include <algorithm>
#include <limits>

namespace gaitopt {

bool factorInertiaMatrix(const Model& model, Workspace& ws) {
  Eigen::MatrixXd& F = ws.H_ltdl;
  F = ws.H;
  const int nb = static_cast<int>(model.bodies.size());
  const int* ancestors = model.ancestor_coordinates.data();
  double d_min = std::numeric_limits<double>::infinity(), d_max = 0.0;
  // Leaves first: every body comes after its parent in Model::bodies.
  for (int k = nb - 1; k >= 0; --k) {
    const int ck = model.bodies[k].coordinate;
    const double dk = F(ck, ck);
    if (!(dk > 0.0)) return false;
    d_min = std::min(d_min, dk);
    d_max = std::max(d_max, dk);
    const int end = model.ancestors_begin[k + 1];
    // The ancestors of ancestor i are the rest of k's list after it.
    for (int p = model.ancestors_begin[k]; p < end; ++p) {
      const int ci = ancestors[p];
      const double a = F(ck, ci) / dk;
      for (int q = p; q < end; ++q) F(ci, ancestors[q]) -= F(ck, ancestors[q]) * a;
      F(ck, ci) = a;
    }
  }
  return d_min > 1e-12 * d_max;
}

namespace {

// H^-1 b in place from the factors, b's entry (r, c) at data[r * row_step + c * col_step]:
// row operations on maps of raw memory, because Eigen's row blocks of a dynamic matrix cost
// more in their set-up than in their arithmetic at these sizes. kUnitColumns: b is row-major,
// so a row's entries are contiguous and the operations vectorise.
template <bool kUnitColumns>
void solveInPlace(const Model& model, const Workspace& ws, double* data, Eigen::Index row_step,
                  Eigen::Index col_step, Eigen::Index cols) {
  using Stride = Eigen::InnerStride<kUnitColumns ? 1 : Eigen::Dynamic>;
  using Row = Eigen::Map<Eigen::Matrix<double, 1, Eigen::Dynamic>, Eigen::Unaligned, Stride>;
  const Eigen::MatrixXd& F = ws.H_ltdl;
  const int nb = static_cast<int>(model.bodies.size());
  const int* ancestors = model.ancestor_coordinates.data();
  const int* begin = model.ancestors_begin.data();
  const auto row = [&](int r) { return Row(data + r * row_step, cols, Stride(col_step)); };
  // L^T z = b, leaves first.
  for (int k = nb - 1; k >= 0; --k) {
    const int ck = model.bodies[k].coordinate;
    for (int p = begin[k]; p < begin[k + 1]; ++p) {
      row(ancestors[p]) -= F(ck, ancestors[p]) * row(ck);
    }
  }
  for (int k = 0; k < nb; ++k) {
    const int ck = model.bodies[k].coordinate;
    row(ck) /= F(ck, ck);
  }
  // L x = D^-1 z, root first.
  for (int k = 0; k < nb; ++k) {
    const int ck = model.bodies[k].coordinate;
    for (int p = begin[k]; p < begin[k + 1]; ++p)
      row(ck) -= F(ck, ancestors[p]) * row(ancestors[p]);
  }
}

}  // namespace

void solveInertia(const Model& model, const Workspace& ws, Eigen::Ref<Eigen::MatrixXd> b) {
  solveInPlace<false>(model, ws, b.data(), 1, b.outerStride(), b.cols());
}

void solveInertiaRows(const Model& model, const Workspace& ws, Eigen::Ref<RowMatrixXd> b) {
  solveInPlace<true>(model, ws, b.data(), b.outerStride(), 1, b.cols());
}

}  // namespace gaitopt
