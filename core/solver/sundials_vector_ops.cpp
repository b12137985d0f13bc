// Vectorised operations of SUNDIALS's serial vectors (sundials_handles.hpp: useVectorisedOps).
//
// Debian 12's SUNDIALS 6.4.1 is compiled without optimisation: its serial vector kernels keep
// the loop counter on the stack and run one scalar element per several cycles, and they were
// more than half of a physical five-link solve's time (perf; docs/performance.md).
// The same operations here, as Eigen expressions compiled with the core's flags, with the
// serial module's semantics. Every operation is element-wise, so an output may be any of its
// inputs (the serial module allows z = x or y, and a fused operation's output its first input).
#include <nvector/nvector_serial.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "core/solver/sundials_handles.hpp"

namespace gaitopt::sundials {
namespace {

using Array = Eigen::Map<Eigen::ArrayXd>;

Array arr(N_Vector v) { return {NV_DATA_S(v), static_cast<Eigen::Index>(NV_LENGTH_S(v))}; }

void linearSum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  arr(z) = a * arr(x) + b * arr(y);
}

void constant(sunrealtype c, N_Vector z) { arr(z).setConstant(c); }
void product(N_Vector x, N_Vector y, N_Vector z) { arr(z) = arr(x) * arr(y); }
void quotient(N_Vector x, N_Vector y, N_Vector z) { arr(z) = arr(x) / arr(y); }
void scale(sunrealtype c, N_Vector x, N_Vector z) { arr(z) = c * arr(x); }
void absolute(N_Vector x, N_Vector z) { arr(z) = arr(x).abs(); }
void inverse(N_Vector x, N_Vector z) { arr(z) = arr(x).inverse(); }
void addConstant(N_Vector x, sunrealtype b, N_Vector z) { arr(z) = arr(x) + b; }
sunrealtype dotProduct(N_Vector x, N_Vector y) { return (arr(x) * arr(y)).sum(); }
sunrealtype maxNorm(N_Vector x) { return NV_LENGTH_S(x) > 0 ? arr(x).abs().maxCoeff() : 0.0; }

// sum (x_i w_i)^2, over all i or over those with id_i > 0: the norms' common sums.
sunrealtype squaredSum(N_Vector x, N_Vector w) { return (arr(x) * arr(w)).square().sum(); }
sunrealtype maskedSquaredSum(N_Vector x, N_Vector w, N_Vector id) {
  return (arr(id) > 0.0).select((arr(x) * arr(w)).square(), 0.0).sum();
}

sunrealtype wrmsNorm(N_Vector x, N_Vector w) {
  return std::sqrt(squaredSum(x, w) / static_cast<double>(NV_LENGTH_S(x)));
}

sunrealtype wrmsNormMask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(maskedSquaredSum(x, w, id) / static_cast<double>(NV_LENGTH_S(x)));
}

sunrealtype minimum(N_Vector x) {
  return NV_LENGTH_S(x) > 0 ? arr(x).minCoeff() : std::numeric_limits<double>::max();
}

sunrealtype weightedL2Norm(N_Vector x, N_Vector w) { return std::sqrt(squaredSum(x, w)); }

sunrealtype l1Norm(N_Vector x) { return arr(x).abs().sum(); }

void compare(sunrealtype c, N_Vector x, N_Vector z) { arr(z) = (arr(x).abs() >= c).cast<double>(); }

// z = sum_i c_i X_i; z may be X_0.
int linearCombination(int nvec, sunrealtype* c, N_Vector* X, N_Vector z) {
  Array zd = arr(z);
  zd = c[0] * arr(X[0]);
  int i = 1;
  // Two at a time halves the passes over z.
  for (; i + 1 < nvec; i += 2) zd += c[i] * arr(X[i]) + c[i + 1] * arr(X[i + 1]);
  if (i < nvec) zd += c[i] * arr(X[i]);
  return 0;
}

// Z_i = a_i x + Y_i; Z_i may be Y_i.
int scaleAddMulti(int nvec, sunrealtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  for (int i = 0; i < nvec; ++i) arr(Z[i]) = a[i] * arr(x) + arr(Y[i]);
  return 0;
}

int dotProductMulti(int nvec, N_Vector x, N_Vector* Y, sunrealtype* dots) {
  for (int i = 0; i < nvec; ++i) dots[i] = dotProduct(x, Y[i]);
  return 0;
}

int linearSumArray(int nvec, sunrealtype a, N_Vector* X, sunrealtype b, N_Vector* Y, N_Vector* Z) {
  for (int i = 0; i < nvec; ++i) linearSum(a, X[i], b, Y[i], Z[i]);
  return 0;
}

int scaleArray(int nvec, sunrealtype* c, N_Vector* X, N_Vector* Z) {
  for (int i = 0; i < nvec; ++i) scale(c[i], X[i], Z[i]);
  return 0;
}

int constantArray(int nvec, sunrealtype c, N_Vector* Z) {
  for (int i = 0; i < nvec; ++i) constant(c, Z[i]);
  return 0;
}

int wrmsNormArray(int nvec, N_Vector* X, N_Vector* W, sunrealtype* norms) {
  for (int i = 0; i < nvec; ++i) norms[i] = wrmsNorm(X[i], W[i]);
  return 0;
}

int wrmsNormMaskArray(int nvec, N_Vector* X, N_Vector* W, N_Vector id, sunrealtype* norms) {
  for (int i = 0; i < nvec; ++i) norms[i] = wrmsNormMask(X[i], W[i], id);
  return 0;
}

// Z[j][i] = a_j X_i + Y[j][i].
int scaleAddMultiArray(int nvec, int nsum, sunrealtype* a, N_Vector* X, N_Vector** Y,
                       N_Vector** Z) {
  for (int i = 0; i < nvec; ++i)
    for (int j = 0; j < nsum; ++j) arr(Z[j][i]) = a[j] * arr(X[i]) + arr(Y[j][i]);
  return 0;
}

// Z_i = sum_j c_j X[j][i]; Z_i may be X[0][i].
int linearCombinationArray(int nvec, int nsum, sunrealtype* c, N_Vector** X, N_Vector* Z) {
  for (int i = 0; i < nvec; ++i) {
    Array zd = arr(Z[i]);
    zd = c[0] * arr(X[0][i]);
    for (int j = 1; j < nsum; ++j) zd += c[j] * arr(X[j][i]);
  }
  return 0;
}

}  // namespace

void useVectorisedOps(N_Vector v) {
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linearSum;
  ops->nvconst = constant;
  ops->nvprod = product;
  ops->nvdiv = quotient;
  ops->nvscale = scale;
  ops->nvabs = absolute;
  ops->nvinv = inverse;
  ops->nvaddconst = addConstant;
  ops->nvdotprod = dotProduct;
  ops->nvmaxnorm = maxNorm;
  ops->nvwrmsnorm = wrmsNorm;
  ops->nvwrmsnormmask = wrmsNormMask;
  ops->nvmin = minimum;
  ops->nvwl2norm = weightedL2Norm;
  ops->nvl1norm = l1Norm;
  ops->nvcompare = compare;
  ops->nvlinearcombination = linearCombination;
  ops->nvscaleaddmulti = scaleAddMulti;
  ops->nvdotprodmulti = dotProductMulti;
  ops->nvlinearsumvectorarray = linearSumArray;
  ops->nvscalevectorarray = scaleArray;
  ops->nvconstvectorarray = constantArray;
  ops->nvwrmsnormvectorarray = wrmsNormArray;
  ops->nvwrmsnormmaskvectorarray = wrmsNormMaskArray;
  ops->nvscaleaddmultivectorarray = scaleAddMultiArray;
  ops->nvlinearcombinationvectorarray = linearCombinationArray;
  // The local reductions serve parallel vectors' global ones; the serial module's are kept
  // consistent with the global operations above.
  ops->nvdotprodlocal = dotProduct;
  ops->nvmaxnormlocal = maxNorm;
  ops->nvminlocal = minimum;
  ops->nvl1normlocal = l1Norm;
  ops->nvwsqrsumlocal = squaredSum;
  ops->nvwsqrsummasklocal = maskedSquaredSum;
}

}  // namespace gaitopt::sundials
