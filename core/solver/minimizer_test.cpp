#include "core/solver/minimizer.hpp"

#include <gtest/gtest.h>

namespace gaitopt {
namespace {

// f(x) = sum_i (100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2), minimum 0 at x = 1.
class Rosenbrock : public Objective {
 public:
  bool evaluate(const Eigen::VectorXd& x, double* f, Eigen::VectorXd* g) override {
    *f = 0.0;
    if (g) g->setZero(x.size());
    for (int i = 0; i + 1 < x.size(); ++i) {
      const double a = x(i + 1) - x(i) * x(i), b = 1.0 - x(i);
      *f += 100.0 * a * a + b * b;
      if (g) {
        (*g)(i) += -400.0 * a * x(i) - 2.0 * b;
        (*g)(i + 1) += 200.0 * a;
      }
    }
    return true;
  }
};

// f(x) = (1/2) x' A x - b' x with A = diag(1 .. 1000): ill-conditioned quadratic.
class Quadratic : public Objective {
 public:
  explicit Quadratic(int n)
      : a(Eigen::VectorXd::LinSpaced(n, 1.0, 1000.0)), b(Eigen::VectorXd::Ones(n)) {}
  bool evaluate(const Eigen::VectorXd& x, double* f, Eigen::VectorXd* g) override {
    *f = 0.5 * x.dot(a.cwiseProduct(x)) - b.dot(x);
    if (g) *g = a.cwiseProduct(x) - b;
    ++evaluations;
    return true;
  }
  Eigen::VectorXd a, b;
  int evaluations = 0;
};

class Minimizer : public ::testing::TestWithParam<MinimizerType> {};

TEST_P(Minimizer, SolvesRosenbrock) {
  Rosenbrock f;
  Eigen::VectorXd x = Eigen::VectorXd::Constant(6, -1.2);
  MinimizerOptions o;
  o.type = GetParam();
  o.max_iterations = 5000;
  o.function_tolerance = 0.0;  // stop on the gradient test alone
  o.gradient_tolerance = 1e-10;
  const MinimizerSummary s = minimize(f, Eigen::VectorXd::Ones(6), x, o);
  EXPECT_EQ(s.reason, TerminationReason::kConverged) << s.fullReport();
  EXPECT_LT((x - Eigen::VectorXd::Ones(6)).norm(), 1e-5) << s.briefReport();
  EXPECT_LT(s.final_cost, 1e-10);
  EXPECT_EQ(s.iterations, static_cast<int>(s.history.size()));
  EXPECT_GT(s.function_evaluations, s.iterations);
}

// The metric is the problem's natural inner product: with w = diag(A) the quadratic becomes
// perfectly conditioned and both methods finish in one or two iterations.
TEST_P(Minimizer, MetricPreconditions) {
  Quadratic f(50);
  MinimizerOptions o;
  o.type = GetParam();
  o.function_tolerance = 0.0;  // stop on the gradient test alone
  Eigen::VectorXd x = Eigen::VectorXd::Zero(50);
  const MinimizerSummary plain = minimize(f, Eigen::VectorXd::Ones(50), x, o);
  EXPECT_EQ(plain.reason, TerminationReason::kConverged) << plain.briefReport();
  EXPECT_LT((x - f.b.cwiseQuotient(f.a)).norm(), 1e-6);
  x.setZero();
  const MinimizerSummary scaled = minimize(f, f.a, x, o);
  EXPECT_EQ(scaled.reason, TerminationReason::kConverged);
  EXPECT_LE(scaled.iterations, 2) << scaled.fullReport();
  EXPECT_LT(scaled.iterations, plain.iterations);
  EXPECT_LT((x - f.b.cwiseQuotient(f.a)).norm(), 1e-10);
}

// With a gradient reference the test is on that scale and is tried at the start: a start at
// the optimum stops with no iteration; without one, the same start iterates (its own gradient
// is the scale).
TEST_P(Minimizer, AGradientReferenceLetsAStartAtTheOptimumStop) {
  Quadratic f(50);
  MinimizerOptions o;
  o.type = GetParam();
  o.function_tolerance = 0.0;
  o.gradient_tolerance = 1e-6;
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(50);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(50);
  const MinimizerSummary cold = minimize(f, w, x, o);
  ASSERT_EQ(cold.reason, TerminationReason::kConverged) << cold.briefReport();
  Eigen::VectorXd again = x;
  const MinimizerSummary unreferenced = minimize(f, w, again, o);
  EXPECT_GT(unreferenced.iterations, 0);
  again = x;
  o.gradient_reference = cold.initial_gradient_norm;
  const MinimizerSummary referenced = minimize(f, w, again, o);
  EXPECT_EQ(referenced.reason, TerminationReason::kConverged);
  EXPECT_EQ(referenced.iterations, 0) << referenced.briefReport();
  EXPECT_EQ(again, x);
}

TEST_P(Minimizer, StopsAtLimitsAndOnCancel) {
  Rosenbrock f;
  MinimizerOptions o;
  o.type = GetParam();
  o.max_iterations = 3;
  Eigen::VectorXd x = Eigen::VectorXd::Constant(4, -1.2);
  EXPECT_EQ(minimize(f, Eigen::VectorXd::Ones(4), x, o).reason, TerminationReason::kIterationLimit);

  std::atomic<bool> cancel{true};
  o.max_iterations = 100;
  o.cancel = &cancel;
  EXPECT_EQ(minimize(f, Eigen::VectorXd::Ones(4), x, o).reason, TerminationReason::kCancelled);

  o.cancel = nullptr;
  int calls = 0;
  o.callback = [&](const IterationSummary&) { return ++calls < 2; };
  const MinimizerSummary s = minimize(f, Eigen::VectorXd::Ones(4), x, o);
  EXPECT_EQ(s.reason, TerminationReason::kCancelled);
  EXPECT_EQ(calls, 2);
}

// An objective undefined beyond a wall: the line search steps back instead of failing.
class Walled : public Objective {
 public:
  bool evaluate(const Eigen::VectorXd& x, double* f, Eigen::VectorXd* g) override {
    if (x(0) > 2.0) return false;  // e.g. a failed integration
    *f = (x(0) - 1.5) * (x(0) - 1.5);
    if (g) *g = Eigen::VectorXd::Constant(1, 2.0 * (x(0) - 1.5));
    return true;
  }
};

TEST_P(Minimizer, StepsBackFromUndefinedPoints) {
  Walled f;
  MinimizerOptions o;
  o.type = GetParam();
  o.initial_step = 100.0;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  const MinimizerSummary s = minimize(f, Eigen::VectorXd::Ones(1), x, o);
  EXPECT_EQ(s.reason, TerminationReason::kConverged) << s.fullReport();
  EXPECT_NEAR(x(0), 1.5, 1e-6);
}

TEST_P(Minimizer, NonFiniteStartIsReported) {
  Walled f;
  MinimizerOptions o;
  o.type = GetParam();
  Eigen::VectorXd x = Eigen::VectorXd::Constant(1, 3.0);
  const MinimizerSummary s = minimize(f, Eigen::VectorXd::Ones(1), x, o);
  EXPECT_EQ(s.reason, TerminationReason::kNonFinite);
  EXPECT_FALSE(s.usable());
}

INSTANTIATE_TEST_SUITE_P(Types, Minimizer,
                         ::testing::Values(MinimizerType::kConjugateGradient,
                                           MinimizerType::kLbfgs),
                         [](const auto& info) {
                           return info.param == MinimizerType::kLbfgs ? "Lbfgs"
                                                                      : "ConjugateGradient";
                         });

TEST(MinimizerOptions, ValidateNamesTheOption) {
  MinimizerOptions o;
  EXPECT_EQ(o.validate(), "");
  o.lbfgs_memory = 0;
  EXPECT_NE(o.validate().find("lbfgs_memory"), std::string::npos);
  o = {};
  o.wolfe_c1 = 0.95;
  EXPECT_NE(o.validate().find("wolfe_c1"), std::string::npos);
  o = {};
  o.gradient_reference = -1.0;
  EXPECT_NE(o.validate().find("gradient_reference"), std::string::npos);
}

}  // namespace
}  // namespace gaitopt
