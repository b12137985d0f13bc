// The vectorised serial-vector operations against SUNDIALS's own serial module: the same
// results (to the rounding of a reordered sum) for every operation CVODES can call, in place
// and out of place, and on clones, which must inherit them.
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>

#include <Eigen/Core>
#include <random>
#include <utility>
#include <vector>

#include "core/solver/sundials_handles.hpp"

namespace gaitopt::sundials {
namespace {

using Eigen::VectorXd;

// Relative to the operands' size: reductions are summed in another order.
constexpr double kTolerance = 1e-14;

class VectorisedOps : public ::testing::Test {
 protected:
  static constexpr long kLength = 37;  // not a multiple of any SIMD width

  Vector fast(const VectorXd& values) {
    Vector v = makeVector(kLength, context_.get());
    view(v.get()) = values;
    return v;
  }
  Vector plain(const VectorXd& values) {
    Vector v(N_VNew_Serial(kLength, context_.get()));
    view(v.get()) = values;
    return v;
  }
  VectorXd random() {
    VectorXd x(kLength);
    for (double& e : x) e = uniform_(engine_);
    return x;
  }

  Context context_ = makeContext();
  std::mt19937 engine_{7};
  std::uniform_real_distribution<double> uniform_{-2.0, 2.0};
};

void expectNear(N_Vector a, N_Vector b) {
  const VectorXd x = view(a), y = view(b);
  EXPECT_LE((x - y).lpNorm<Eigen::Infinity>(), kTolerance * (1.0 + y.lpNorm<Eigen::Infinity>()));
}

TEST_F(VectorisedOps, ClonesInheritThem) {
  Vector x = fast(random());
  Vector clone(N_VClone(x.get()));
  EXPECT_EQ(clone->ops->nvlinearsum, x->ops->nvlinearsum);
  EXPECT_EQ(clone->ops->nvwrmsnorm, x->ops->nvwrmsnorm);
  EXPECT_NE(x->ops->nvlinearsum, &N_VLinearSum_Serial);
}

TEST_F(VectorisedOps, LinearSumInEveryAliasing) {
  const VectorXd xv = random(), yv = random();
  const std::pair<double, double> coefficients[] = {
      {1.0, 1.0}, {1.0, -1.0}, {-1.0, 1.0}, {0.3, -2.5}};
  for (const auto& [a, b] : coefficients) {
    Vector x = fast(xv), y = fast(yv), z = fast(random());
    Vector px = plain(xv), py = plain(yv), pz = plain(random());
    N_VLinearSum(a, x.get(), b, y.get(), z.get());
    N_VLinearSum_Serial(a, px.get(), b, py.get(), pz.get());
    expectNear(z.get(), pz.get());
    N_VLinearSum(a, x.get(), b, y.get(), y.get());  // z = y
    N_VLinearSum_Serial(a, px.get(), b, py.get(), py.get());
    expectNear(y.get(), py.get());
    N_VLinearSum(a, x.get(), b, y.get(), x.get());  // z = x
    N_VLinearSum_Serial(a, px.get(), b, py.get(), px.get());
    expectNear(x.get(), px.get());
  }
}

TEST_F(VectorisedOps, ElementWiseOperations) {
  const VectorXd xv = random(), yv = random().array() + 3.0;  // y > 0 for the quotient
  Vector x = fast(xv), y = fast(yv), z = fast(random());
  Vector px = plain(xv), py = plain(yv), pz = plain(random());
  N_VProd(x.get(), y.get(), z.get());
  N_VProd_Serial(px.get(), py.get(), pz.get());
  expectNear(z.get(), pz.get());
  N_VDiv(x.get(), y.get(), z.get());
  N_VDiv_Serial(px.get(), py.get(), pz.get());
  expectNear(z.get(), pz.get());
  N_VScale(-1.7, x.get(), z.get());
  N_VScale_Serial(-1.7, px.get(), pz.get());
  expectNear(z.get(), pz.get());
  N_VAbs(x.get(), z.get());
  N_VAbs_Serial(px.get(), pz.get());
  expectNear(z.get(), pz.get());
  N_VInv(y.get(), z.get());
  N_VInv_Serial(py.get(), pz.get());
  expectNear(z.get(), pz.get());
  N_VAddConst(x.get(), 0.25, z.get());
  N_VAddConst_Serial(px.get(), 0.25, pz.get());
  expectNear(z.get(), pz.get());
  N_VCompare(1.0, x.get(), z.get());
  N_VCompare_Serial(1.0, px.get(), pz.get());
  expectNear(z.get(), pz.get());
  N_VConst(4.5, z.get());
  N_VConst_Serial(4.5, pz.get());
  expectNear(z.get(), pz.get());
  N_VScale(2.0, x.get(), x.get());  // in place
  N_VScale_Serial(2.0, px.get(), px.get());
  expectNear(x.get(), px.get());
}

TEST_F(VectorisedOps, Reductions) {
  const VectorXd xv = random(), wv = random().cwiseAbs(), idv = random();
  Vector x = fast(xv), w = fast(wv), id = fast(idv);
  Vector px = plain(xv), pw = plain(wv), pid = plain(idv);
  auto near = [](double a, double b) { EXPECT_NEAR(a, b, kTolerance * (1.0 + std::abs(b))); };
  near(N_VDotProd(x.get(), w.get()), N_VDotProd_Serial(px.get(), pw.get()));
  near(N_VMaxNorm(x.get()), N_VMaxNorm_Serial(px.get()));
  near(N_VWrmsNorm(x.get(), w.get()), N_VWrmsNorm_Serial(px.get(), pw.get()));
  near(N_VWrmsNormMask(x.get(), w.get(), id.get()),
       N_VWrmsNormMask_Serial(px.get(), pw.get(), pid.get()));
  near(N_VMin(x.get()), N_VMin_Serial(px.get()));
  near(N_VWL2Norm(x.get(), w.get()), N_VWL2Norm_Serial(px.get(), pw.get()));
  near(N_VL1Norm(x.get()), N_VL1Norm_Serial(px.get()));
  near(N_VWSqrSumLocal(x.get(), w.get()), N_VWSqrSumLocal_Serial(px.get(), pw.get()));
  near(N_VWSqrSumMaskLocal(x.get(), w.get(), id.get()),
       N_VWSqrSumMaskLocal_Serial(px.get(), pw.get(), pid.get()));
}

// The fused and vector-array operations against their definitions by the plain ones.
TEST_F(VectorisedOps, FusedAndArrayOperations) {
  constexpr int n = 5;
  std::vector<VectorXd> xs, ys;
  for (int i = 0; i < n; ++i) xs.push_back(random()), ys.push_back(random());
  std::vector<Vector> X, Y, Z, PX, PY, PZ;
  for (int i = 0; i < n; ++i) {
    X.push_back(fast(xs[i])), Y.push_back(fast(ys[i])), Z.push_back(fast(random()));
    PX.push_back(plain(xs[i])), PY.push_back(plain(ys[i])), PZ.push_back(plain(random()));
  }
  auto raw = [](std::vector<Vector>& v) {
    std::vector<N_Vector> r;
    for (Vector& e : v) r.push_back(e.get());
    return r;
  };
  std::vector<N_Vector> x = raw(X), y = raw(Y), z = raw(Z), px = raw(PX), py = raw(PY),
                        pz = raw(PZ);
  double c[n] = {0.5, -1.0, 2.0, 0.25, 1.0};

  // z = sum c_i x_i, out of place and into x_0.
  N_VLinearCombination(n, c, x.data(), z[0]);
  N_VScale_Serial(c[0], px[0], pz[0]);
  for (int i = 1; i < n; ++i) N_VLinearSum_Serial(c[i], px[i], 1.0, pz[0], pz[0]);
  expectNear(z[0], pz[0]);
  Vector in_place = fast(xs[0]), plain_in_place = plain(xs[0]);
  std::vector<N_Vector> xi = x, pxi = px;
  xi[0] = in_place.get(), pxi[0] = plain_in_place.get();
  N_VLinearCombination(n, c, xi.data(), xi[0]);
  N_VScale_Serial(c[0], pxi[0], pxi[0]);
  for (int i = 1; i < n; ++i) N_VLinearSum_Serial(c[i], pxi[i], 1.0, pxi[0], pxi[0]);
  expectNear(xi[0], pxi[0]);

  // Z_i = c_i x_0 + Y_i, and in place into Y_i.
  N_VScaleAddMulti(n, c, x[0], y.data(), z.data());
  for (int i = 0; i < n; ++i) N_VLinearSum_Serial(c[i], px[0], 1.0, py[i], pz[i]);
  for (int i = 0; i < n; ++i) expectNear(z[i], pz[i]);
  N_VScaleAddMulti(n, c, x[0], y.data(), y.data());
  for (int i = 0; i < n; ++i) N_VLinearSum_Serial(c[i], px[0], 1.0, py[i], py[i]);
  for (int i = 0; i < n; ++i) expectNear(y[i], py[i]);

  double dots[n], norms[n];
  N_VDotProdMulti(n, x[0], y.data(), dots);
  N_VWrmsNormVectorArray(n, x.data(), y.data(), norms);
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(dots[i], N_VDotProd_Serial(px[0], py[i]), kTolerance * 100);
    EXPECT_NEAR(norms[i], N_VWrmsNorm_Serial(px[i], py[i]), kTolerance * 10);
  }

  N_VLinearSumVectorArray(n, 0.5, x.data(), -2.0, y.data(), z.data());
  for (int i = 0; i < n; ++i) N_VLinearSum_Serial(0.5, px[i], -2.0, py[i], pz[i]);
  for (int i = 0; i < n; ++i) expectNear(z[i], pz[i]);
  N_VScaleVectorArray(n, c, x.data(), z.data());
  for (int i = 0; i < n; ++i) N_VScale_Serial(c[i], px[i], pz[i]);
  for (int i = 0; i < n; ++i) expectNear(z[i], pz[i]);
  N_VConstVectorArray(n, -3.0, z.data());
  for (int i = 0; i < n; ++i) N_VConst_Serial(-3.0, pz[i]);
  for (int i = 0; i < n; ++i) expectNear(z[i], pz[i]);

  // Arrays of sums: Z[j][i] = c_j X_i + Y[j][i] (nsum 2 over nvec n), and
  // Z_i = sum_j c_j W[j][i] with W = (X, Y).
  N_Vector* Yj[2] = {y.data(), x.data()};
  N_Vector* Zj[2] = {z.data(), y.data()};  // the second in place
  std::vector<VectorXd> expect_z, expect_y;
  for (int i = 0; i < n; ++i) {
    expect_z.push_back(c[0] * view(px[i]) + view(py[i]));
    expect_y.push_back(c[1] * view(px[i]) + view(px[i]));
  }
  N_VScaleAddMultiVectorArray(n, 2, c, x.data(), Yj, Zj);
  for (int i = 0; i < n; ++i) {
    EXPECT_LE((view(z[i]) - expect_z[i]).lpNorm<Eigen::Infinity>(), kTolerance * 10);
    EXPECT_LE((view(y[i]) - expect_y[i]).lpNorm<Eigen::Infinity>(), kTolerance * 10);
  }
  N_Vector* W[2] = {z.data(), x.data()};  // the first is the output
  std::vector<VectorXd> expect_w;
  for (int i = 0; i < n; ++i) expect_w.push_back(c[0] * view(z[i]) + c[1] * view(x[i]));
  N_VLinearCombinationVectorArray(n, 2, c, W, z.data());
  for (int i = 0; i < n; ++i)
    EXPECT_LE((view(z[i]) - expect_w[i]).lpNorm<Eigen::Infinity>(), kTolerance * 10);
}

}  // namespace
}  // namespace gaitopt::sundials
