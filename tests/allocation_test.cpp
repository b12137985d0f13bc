// Hot paths allocate nothing per call: this binary replaces malloc and friends with counting
// forwarders to glibc's, so every heap allocation (operator new, Eigen's aligned_malloc, ...)
// made between the markers is seen.
#include <gtest/gtest.h>
#include <malloc.h>

#include <atomic>
#include <cstdlib>

#include "core/dynamics/contact_kinematics.hpp"
#include "core/dynamics/crba.hpp"
#include "core/dynamics/energy.hpp"
#include "core/dynamics/flight_dynamics.hpp"
#include "core/dynamics/hybrid_dynamics.hpp"
#include "core/dynamics/impact_map.hpp"
#include "core/dynamics/kinematics.hpp"
#include "core/dynamics/rnea.hpp"
#include "core/dynamics/rnea_derivatives.hpp"
#include "core/dynamics/support_dynamics.hpp"
#include "core/problem/bolza_dynamics.hpp"
#include "core/problem/physical_penalty.hpp"
#include "core/problem/problem_workspace.hpp"
#include "core/problem/running_cost.hpp"
#include "core/solver/adjoint_gradient.hpp"
#include "tests/support/test_models.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);

void* malloc(size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(size_t n, size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void* memalign(size_t alignment, size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) { return memalign(alignment, size); }
int posix_memalign(void** out, size_t alignment, size_t size) {
  *out = memalign(alignment, size);
  return *out ? 0 : ENOMEM;
}
}

namespace gaitopt {
namespace {

// Heap allocations made by `f` on its second and later calls (the first may size caches).
template <typename F>
long allocationsPerCall(F&& f) {
  f();
  const long before = g_allocations.load();
  for (int i = 0; i < 5; ++i) f();
  return (g_allocations.load() - before) / 5;
}

class Allocation : public ::testing::TestWithParam<testing::ModelFactory> {};

TEST_P(Allocation, CountingAllocatorSeesAllocations) {
  // The counter itself must work, or the test below could not fail.
  EXPECT_GE(allocationsPerCall([] {
              Eigen::VectorXd v(100);
              v.setZero();
            }),
            1);
}

TEST_P(Allocation, HotPathsAllocateNothing) {
  const auto model = GetParam()();
  Workspace ws(*model);
  FlightDynamics flight(*model);
  SupportDynamics support(*model);
  ImpactMap impact(*model);
  std::mt19937 rng(1);
  const Eigen::VectorXd x = testing::randomCoordinates(*model, rng);
  const Eigen::VectorXd xd = testing::randomVelocities(*model, rng);
  const Eigen::VectorXd xdd = testing::randomVelocities(*model, rng);
  const Eigen::VectorXd n = testing::randomVector(model->n_actuated, 10.0, rng);
  const Eigen::VectorXd f = testing::randomVector(model->contact_dim(), 100.0, rng);
  const int ns = model->n_support();
  bool ok = true;  // every call below must also succeed

  EXPECT_EQ(allocationsPerCall([&] { forwardKinematics(*model, ws, x, xd, xdd); }), 0);
  EXPECT_EQ(allocationsPerCall([&] { crba(*model, ws, x); }), 0);
  EXPECT_EQ(allocationsPerCall([&] { nonLinearEffects(*model, ws, x, xd); }), 0);
  EXPECT_EQ(allocationsPerCall([&] { rnea(*model, ws, x, xd, xdd); }), 0);
  EXPECT_EQ(allocationsPerCall([&] { rneaDerivatives(*model, ws, x, xd, xdd, 0, f.data()); }), 0);
  EXPECT_EQ(allocationsPerCall([&] {
              forwardKinematics(*model, ws, x, xd);
              contactJacobian(*model, ws, 0);
              contactJacobianTimeDerivative(*model, ws, 0);
            }),
            0);
  EXPECT_EQ(allocationsPerCall([&] { contactVelocityDerivative(*model, ws, 1, x, xd); }), 0);
  EXPECT_EQ(allocationsPerCall([&] { ok &= flightForwardDynamics(*model, ws, x, xd, n, flight); }),
            0);
  EXPECT_EQ(allocationsPerCall(
                [&] { ok &= flightForwardDynamicsDerivatives(*model, ws, x, xd, n, flight); }),
            0);
  EXPECT_EQ(allocationsPerCall([&] {
              ok &= supportForwardDynamics(*model, ws, 0, x.head(ns), xd.head(ns), n, support);
            }),
            0);
  EXPECT_EQ(allocationsPerCall([&] {
              ok &= supportForwardDynamicsDerivatives(*model, ws, 0, x.head(ns), xd.head(ns), n,
                                                      support);
            }),
            0);
  FlightHybrid flight_hybrid(*model);
  SupportHybrid support_hybrid(*model);
  EXPECT_EQ(
      allocationsPerCall([&] { ok &= flightHybridDynamics(*model, ws, x, xd, n, flight_hybrid); }),
      0);
  EXPECT_EQ(allocationsPerCall([&] {
              ok &= flightHybridDynamicsDerivatives(*model, ws, x, xd, n, flight_hybrid);
            }),
            0);
  EXPECT_EQ(allocationsPerCall([&] {
              ok &=
                  supportHybridDynamics(*model, ws, 0, x.head(ns), xd.head(ns), n, support_hybrid);
            }),
            0);
  EXPECT_EQ(allocationsPerCall([&] {
              ok &= supportHybridDynamicsDerivatives(*model, ws, 0, x.head(ns), xd.head(ns), n,
                                                     support_hybrid);
            }),
            0);
  EXPECT_EQ(allocationsPerCall([&] { ok &= impactMap(*model, ws, 1, x, xd, impact); }), 0);
  EXPECT_EQ(allocationsPerCall([&] { ok &= impactMapDerivatives(*model, ws, 1, x, xd, impact); }),
            0);
  EXPECT_EQ(allocationsPerCall([&] {
              static_cast<void>(kineticEnergy(*model, ws, x, xd) + potentialEnergy(*model, ws, x));
            }),
            0);
  EXPECT_EQ(allocationsPerCall([&] { momentum(*model, ws, x, xd); }), 0);
  EXPECT_TRUE(ok);
}

INSTANTIATE_TEST_SUITE_P(Models, Allocation, testing::bundledModels(), testing::bundledModelName);

// The right-hand sides CVODES calls thousands of times per solve: the Bolza dynamics with
// their Jacobians, the running costs and the physical penalty with its gradients.
TEST(Allocation, BolzaRightHandSidesAllocateNothing) {
  const GaitProblem p = testing::fiveLinkRunningProblem();
  ProblemWorkspace ws(p);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(p.nz);
  z.segment(p.xs(), p.ns) << 0.2, 0.3, -0.3, 0.4, 0.05;
  z.segment(p.xsd(), p.ns) << 0.5, -1.0, 0.8, 1.2, 0.1;
  z.segment(p.xf(), p.nq) << 0.2, 0.4, -0.2, 0.4, 0.0, 0.3, 0.9;
  z.segment(p.xfd(), p.nq) << 1.0, -1.0, 1.0, -1.0, 0.2, 1.0, -0.5;
  z(p.alpha()) = 0.6;
  // Joint accelerations that drive the torques past the limits.
  Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(p.nv(), -400.0, 400.0);
  Eigen::VectorXd f(p.nz), dz(p.nz), dv(p.nv());
  Eigen::MatrixXd A(p.nz, p.nz), B(p.nz, p.nv());
  PhysicalConstraints all;
  all.normal_force = all.friction = all.foot_clearance = all.torque_limits = all.velocity_limits =
      all.joint_limits = true;
  PhysicalPenalty penalty(p, all);
  CostOptions positive;
  positive.type = CostType::kPositiveWork;
  bool ok = true;
  double value = 0.0;
  EXPECT_EQ(allocationsPerCall([&] { ok &= phaseDynamics(p, ws, z, v, false); }), 0);
  EXPECT_EQ(allocationsPerCall([&] { ok &= bolzaDynamics(p, ws, z, v, f, nullptr, nullptr); }), 0);
  EXPECT_EQ(allocationsPerCall([&] { ok &= bolzaDynamics(p, ws, z, v, f, &A, &B); }), 0);
  EXPECT_EQ(allocationsPerCall([&] { value += netWorkIntegrand(p, ws, z, &dz, &dv); }), 0);
  EXPECT_EQ(allocationsPerCall([&] { value += runningCost(p, positive, ws, z, &dz, &dv); }), 0);
  EXPECT_EQ(allocationsPerCall([&] { value += torqueRegularisation(p, 1e-4, ws, &dz, &dv); }), 0);
  EXPECT_EQ(allocationsPerCall([&] { ok &= penalty.integrand(ws, z, value, &dz, &dv); }), 0);
  EXPECT_TRUE(ok);
  EXPECT_GT(value, 0.0);  // the penalty saw violations, so its gradient branches ran
}

// The costate solves: CVODES calls the costate's and the quadratures' right-hand sides
// thousands of times per gradient. (Its forward solves allocate a checkpoint record per node
// interval inside CVODES, which no option avoids.)
TEST(Allocation, CostateSolvesAllocateNothing) {
  for (const GaitProblem& p :
       {testing::fiveLinkRunningProblem(), testing::biped12RunningProblem()}) {
    const int M = 6;
    AdjointOptions options;
    options.cost.type = CostType::kPositiveWork;
    options.physical.normal_force = options.physical.friction = options.physical.foot_clearance =
        options.physical.torque_limits = options.physical.velocity_limits =
            options.physical.joint_limits = true;
    AdjointGradient adjoint(p, M, options);
    const Eigen::VectorXd z0p = testing::runningTestPoint(p);
    const Eigen::MatrixXd V =
        Eigen::VectorXd::LinSpaced(M, -20.0, 20.0) * Eigen::RowVectorXd::Ones(p.nv());
    ObjectiveValue value;
    Eigen::VectorXd grad_z0p;
    Eigen::MatrixXd grad_V, dc_dz0p, dc_dV;
    // The first evaluation creates the backward problems and sizes the outputs.
    ASSERT_TRUE(adjoint.evaluate(z0p, V, value, grad_z0p, grad_V, dc_dz0p, dc_dV).ok);
    const Eigen::MatrixXd W = 0.5 * V;
    ASSERT_TRUE(adjoint.evaluate(z0p, W, value).ok);
    const long before = g_allocations.load();
    // The gradient and the Jacobian at the point just integrated: the costates alone.
    const bool ok = adjoint.evaluate(z0p, W, value, grad_z0p, grad_V, dc_dz0p, dc_dV).ok;
    EXPECT_EQ(g_allocations.load() - before, 0);
    EXPECT_TRUE(ok);
    EXPECT_EQ(adjoint.stats().forward_steps, 0);  // the forward solve was the one before
    EXPECT_GT(adjoint.stats().backward_steps, 0);
    EXPECT_GT(value.physical_penalty, 0.0);  // the penalty's derivative branches ran
  }
}

}  // namespace
}  // namespace gaitopt
