// Both minimisers on standard test functions.
#include <gtest/gtest.h>

#include <cmath>

#include "quadplan/backend/gcopter/lbfgs.h"

using namespace quadplan;
using namespace quadplan::gcopter;

namespace {

// Extended Rosenbrock: sum 100 (x_{2i+1} - x_{2i}^2)^2 + (1 - x_{2i})^2, minimum 0 at 1.
double rosenbrock(const Eigen::VectorXd& x, Eigen::VectorXd* g) {
  double f = 0.0;
  g->setZero(x.size());
  for (int i = 0; i + 1 < x.size(); i += 2) {
    const double a = x(i + 1) - x(i) * x(i), b = 1.0 - x(i);
    f += 100.0 * a * a + b * b;
    (*g)(i) += -400.0 * a * x(i) - 2.0 * b;
    (*g)(i + 1) += 200.0 * a;
  }
  return f;
}

// Ill-conditioned convex quadratic, condition number 1e4.
double quadratic(const Eigen::VectorXd& x, Eigen::VectorXd* g) {
  const int n = static_cast<int>(x.size());
  double f = 0.0;
  for (int i = 0; i < n; ++i) {
    const double d = std::pow(1e4, static_cast<double>(i) / (n - 1));
    f += 0.5 * d * (x(i) - 1.0) * (x(i) - 1.0);
    (*g)(i) = d * (x(i) - 1.0);
  }
  return f;
}

// A sum of smoothed absolute values (kinks at scale 1e-3): the kind of nearly nonsmooth
// objective the exact penalties create.
double smoothedAbs(const Eigen::VectorXd& x, Eigen::VectorXd* g) {
  double f = 0.0;
  const double eps = 1e-3;
  for (int i = 0; i < x.size(); ++i) {
    const double y = x(i) - 0.1 * (i + 1);
    const double r = std::sqrt(y * y + eps * eps);
    f += (i + 1) * r + 0.01 * x(i) * x(i);
    (*g)(i) = (i + 1) * y / r + 0.02 * x(i);
  }
  return f;
}

using Minimizer = MinimizerReport (*)(const Objective&, Eigen::VectorXd*, const MinimizerOptions&,
                                      const StopCondition&);

class MinimizerTest : public ::testing::TestWithParam<int> {
 protected:
  Minimizer fn() const { return GetParam() == 0 ? &minimizeLbfgs : &minimizeCeres; }
  const char* label() const { return GetParam() == 0 ? "lbfgs" : "ceres"; }
};

}  // namespace

TEST_P(MinimizerTest, Rosenbrock2D) {
  Eigen::VectorXd x(2);
  x << -1.2, 1.0;
  MinimizerOptions o;
  o.rel_cost_tol = 1e-14;
  o.grad_tol = 1e-10;
  const MinimizerReport r = fn()(rosenbrock, &x, o, StopCondition());
  EXPECT_NE(r.status, MinimizerStatus::kNumericalFailure) << label();
  EXPECT_NEAR(x(0), 1.0, 1e-4) << label();
  EXPECT_NEAR(x(1), 1.0, 1e-4) << label();
  EXPECT_LT(r.iterations, 200) << label();
  EXPECT_LT(r.cost, 1e-8);
}

TEST_P(MinimizerTest, Rosenbrock20D) {
  Eigen::VectorXd x = Eigen::VectorXd::Constant(20, -1.0);
  for (int i = 1; i < 20; i += 2) x(i) = 1.0;
  MinimizerOptions o;
  o.rel_cost_tol = 1e-14;
  o.grad_tol = 1e-10;
  const MinimizerReport r = fn()(rosenbrock, &x, o, StopCondition());
  EXPECT_LT((x - Eigen::VectorXd::Ones(20)).norm(), 1e-3) << label() << " " << toString(r.status);
  EXPECT_LT(r.iterations, 500);
}

TEST_P(MinimizerTest, IllConditionedQuadratic) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(50);
  MinimizerOptions o;
  o.rel_cost_tol = 1e-16;
  o.grad_tol = 1e-12;
  const MinimizerReport r = fn()(quadratic, &x, o, StopCondition());
  EXPECT_LT((x - Eigen::VectorXd::Ones(50)).lpNorm<Eigen::Infinity>(), 1e-5)
      << label() << " " << toString(r.status);
}

TEST_P(MinimizerTest, NearlyNonsmooth) {
  Eigen::VectorXd x = Eigen::VectorXd::Constant(10, 2.0);
  MinimizerOptions o;
  o.rel_cost_tol = 1e-12;
  const MinimizerReport r = fn()(smoothedAbs, &x, o, StopCondition());
  for (int i = 0; i < 10; ++i) EXPECT_NEAR(x(i), 0.1 * (i + 1), 2e-3) << label() << " " << i;
  EXPECT_NE(r.status, MinimizerStatus::kNumericalFailure);
}

TEST_P(MinimizerTest, StopConditionAndBadStart) {
  Eigen::VectorXd x(2);
  x << -1.2, 1.0;
  const MinimizerReport r =
      fn()(rosenbrock, &x, MinimizerOptions(), StopCondition::afterSeconds(-1.0));
  EXPECT_EQ(r.status, MinimizerStatus::kStopped) << label();
  StopCondition cancelled;
  cancelled.cancel();
  EXPECT_EQ(fn()(rosenbrock, &x, MinimizerOptions(), cancelled).status, MinimizerStatus::kStopped);
  const Objective nan = [](const Eigen::VectorXd&, Eigen::VectorXd* g) {
    g->setZero();
    return std::nan("");
  };
  EXPECT_NE(fn()(nan, &x, MinimizerOptions(), StopCondition()).status, MinimizerStatus::kConverged);
}

TEST(Lbfgs, RelativeCostToleranceStopsEarly) {
  Eigen::VectorXd x(2), y(2);
  x << -1.2, 1.0;
  y = x;
  MinimizerOptions loose, tight;
  loose.rel_cost_tol = 1e-2;
  tight.rel_cost_tol = 1e-12;
  const auto a = minimizeLbfgs(rosenbrock, &x, loose, StopCondition());
  const auto b = minimizeLbfgs(rosenbrock, &y, tight, StopCondition());
  EXPECT_EQ(a.status, MinimizerStatus::kConverged);
  EXPECT_LT(a.iterations, b.iterations);
  // Deterministic: the same run gives the same iterate bit for bit.
  Eigen::VectorXd z(2);
  z << -1.2, 1.0;
  const auto c = minimizeLbfgs(rosenbrock, &z, tight, StopCondition());
  EXPECT_EQ(c.iterations, b.iterations);
  EXPECT_EQ(z(0), y(0));
  EXPECT_EQ(z(1), y(1));
}

// The first trial step of the hand-written L-BFGS moves x by 1 (step 1/|g|). On a 1-D
// quadratic whose minimum is far beyond (or far short of) that, the weak-Wolfe search has to
// grow (shrink) the step: the cubic fit to the bracket ends reaches an acceptable step in
// far fewer trials than doubling (1, 2, ..., 128: 8 trials) or bisection (10 trials).
TEST(Lbfgs, InterpolatingLineSearchNeedsFewTrials) {
  auto quad = [](double centre, double scale) {
    return [centre, scale](const Eigen::VectorXd& x, Eigen::VectorXd* g) {
      (*g)(0) = 2.0 * scale * (x(0) - centre);
      return scale * (x(0) - centre) * (x(0) - centre);
    };
  };
  MinimizerOptions one;
  one.max_iterations = 1;  // evaluations = 1 + the first line search's trials
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  const auto far = minimizeLbfgs(quad(1000.0, 1.0), &x, one, StopCondition());
  EXPECT_EQ(far.iterations, 1);
  EXPECT_LE(far.evaluations, 1 + 4);  // 1, 8, 64, 512
  EXPECT_GT(x(0), 100.0);             // |g| <= 0.9 |g0| holds beyond x = 100
  x.setZero();
  const auto near = minimizeLbfgs(quad(1e-3, 1e6), &x, one, StopCondition());
  EXPECT_EQ(near.iterations, 1);
  EXPECT_LE(near.evaluations, 1 + 6);
  EXPECT_GT(x(0), 1e-4);  // curvature condition
  EXPECT_LT(x(0), 2e-3);  // sufficient decrease
  // And the minimiser still converges on both.
  MinimizerOptions full;
  full.rel_cost_tol = 1e-14;
  x.setZero();
  minimizeLbfgs(quad(1000.0, 1.0), &x, full, StopCondition());
  EXPECT_NEAR(x(0), 1000.0, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Both, MinimizerTest, ::testing::Values(0, 1));
