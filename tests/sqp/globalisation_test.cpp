// The SQP's globalisation: the watchdog against Ipopt on the pendulum swing-ups, and
// its return path on a small NLP where the tentative full steps diverge.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

#include "springbok/solver_ipopt/ipopt_adapter.hpp"
#include "springbok/problem_suite/problem_suite.hpp"
#include "springbok/solver/sqp.hpp"
#include "sqp_test_util.hpp"

namespace sqp = springbok::solver;
namespace suite = springbok::solver::suite;

namespace {

using springbok::testing::options_from_environment;
using springbok::testing::relative_error;

class PendulumAgainstIpopt : public ::testing::TestWithParam<int> {};

// The iteration target on its OCPs with >= 100 stages: no more SQP iterations
// than Ipopt takes on the same problem at the same tolerance (1e-6, both solvers'
// default), to the same local optimum. Without the watchdog the pendulum took 15 / 14
// against Ipopt's 13 (cut steps at delta 0: the full steps raise the violation).
TEST_P(PendulumAgainstIpopt, SqpTakesNoMoreIterationsThanIpoptToTheSameOptimum) {
  auto ocp = suite::make_pendulum_swing_up(GetParam());
  const sqp::SqpResult ours = sqp::solve_sqp(*ocp, options_from_environment());
  sqp::OcpAsNlp nlp(*ocp);
  sqp::IpoptOptions reference;
  reference.tolerance = sqp::SqpOptions{}.tolerance;
  const sqp::IpoptResult ipopt = sqp::solve_with_ipopt(nlp, reference);
  ASSERT_EQ(ours.status, sqp::SqpStatus::converged) << ours.message;
  ASSERT_TRUE(ipopt.converged) << ipopt.message;
  // Both stop at a scaled KKT error of 1e-6: their objectives agree to about that
  // (the swing-up has other local optima, e.g. 14.65 at N = 200, far outside it).
  EXPECT_LE(relative_error(ours.objective, ipopt.objective), 1e-6) << ours.objective << " vs Ipopt " << ipopt.objective;
  EXPECT_LE(ours.iterations, ipopt.iterations) << "watchdog starts " << ours.watchdog_starts << ", returns " << ours.watchdog_returns;
}

INSTANTIATE_TEST_SUITE_P(Stages, PendulumAgainstIpopt, ::testing::Values(100, 200),
                         [](const auto& info) {
                           std::string name = "N";  // (operator+ on a temporary: a GCC 12 -Wrestrict false positive)
                           return name += std::to_string(info.param);
                         });

// min sqrt(1 + x^2)  s.t.  x - y = 0, from x = y = 1.5. The objective is convex
// (f'' = (1 + x^2)^-3/2 > 0: no regularisation), but Newton's step maps x to -x^3,
// so for |x| > 1 every full step overshoots farther: 1.5 -> -3.375 -> 38.4 -> ...
// The first full step is rejected (f rises from 1.80 to 3.52); a watchdog that takes it
// tentatively must give up and return. From x = 1.5, half the step (x = -0.94) passes
// Armijo, after which Newton converges (|x| < 1).
class OvershootingNewton final : public springbok::testing::TwoVariablesOneEqualityNlp {
 public:
  /// The objective's derivatives are refused (a non-finite result) for |x| above this:
  /// at the first tentative point, x = -3.375, when set to 3.
  double derivatives_up_to = sqp::kInfinity;
  void initial_point(sqp::Vec x) const override { x << 1.5, 1.5; }
  void jacobian_structure(std::vector<int>& r, std::vector<int>& c) const override {
    r = {0, 0};
    c = {0, 1};
  }
  void hessian_structure(std::vector<int>& r, std::vector<int>& c) const override {
    r = {0};
    c = {0};
  }
  bool objective(sqp::ConstVec x, double& f) override {
    f = std::sqrt(1.0 + x[0] * x[0]);
    return true;
  }
  bool gradient(sqp::ConstVec x, sqp::Vec g) override {
    g << x[0] / std::sqrt(1.0 + x[0] * x[0]), 0.0;
    return std::abs(x[0]) <= derivatives_up_to;
  }
  bool constraints(sqp::ConstVec x, sqp::Vec g) override {
    g << x[0] - x[1];
    return true;
  }
  bool jacobian(sqp::ConstVec, sqp::Vec v) override {
    v << 1.0, -1.0;
    return true;
  }
  bool hessian(sqp::ConstVec x, double sigma, sqp::ConstVec, sqp::Vec v) override {
    v << sigma * std::pow(1.0 + x[0] * x[0], -1.5);
    return std::abs(x[0]) <= derivatives_up_to;
  }
};

TEST(Watchdog, AFailedWatchdogReturnsToItsStoredIterateAndContinuesAsWithoutIt) {
  OvershootingNewton nlp;
  sqp::SqpOptions off = options_from_environment();
  off.watchdog_iterations = 0;
  const sqp::SqpResult plain = sqp::solve_sqp(nlp, off);
  ASSERT_EQ(plain.status, sqp::SqpStatus::converged) << plain.message;
  EXPECT_EQ(plain.watchdog_starts, 0);
  // The minimiser x = y = 0, f = 1, to the KKT tolerance (|f'| = |x| there).
  EXPECT_NEAR(plain.x[0], 0.0, 1e-6);
  EXPECT_NEAR(plain.objective, 1.0, 1e-12);
  for (int trials = 1; trials <= 3; ++trials) {
    sqp::SqpOptions on = off;
    on.watchdog_iterations = trials;
    on.watchdog_trigger = 0;  // watch the first rejected full step
    const sqp::SqpResult watched = sqp::solve_sqp(nlp, on);
    ASSERT_EQ(watched.status, sqp::SqpStatus::converged) << watched.message;
    // One watchdog, at x = 1.5; every tentative step lands farther out, so it returns.
    EXPECT_EQ(watched.watchdog_starts, 1) << trials;
    EXPECT_EQ(watched.watchdog_returns, 1) << trials;
    // Back at the stored iterate with its step and multipliers, the line search
    // takes the same half step as without the watchdog: the same iterates after it,
    // bit for bit, and the watchdog's trial iterations on top.
    EXPECT_EQ(watched.iterations, plain.iterations + trials);
    EXPECT_EQ(watched.x, plain.x);
    EXPECT_EQ(watched.lambda, plain.lambda);
    EXPECT_EQ(watched.objective, plain.objective);
  }
}

// A tentative point where the derivatives cannot be evaluated is a rejected one too: the
// watchdog returns to its stored iterate and backtracks (without the watchdog the same
// trial point is never accepted, so the solve must not end at it in numerical_failure),
// and the solve continues exactly as without the watchdog: iterates and the final KKT
// error (judged with the stored iterate's derivatives, re-evaluated on the return).
TEST(Watchdog, ATentativePointWithoutDerivativesReturnsToTheStoredIterate) {
  OvershootingNewton nlp;
  nlp.derivatives_up_to = 3.0;
  sqp::SqpOptions off = options_from_environment();
  off.watchdog_iterations = 0;
  const sqp::SqpResult plain = sqp::solve_sqp(nlp, off);
  ASSERT_EQ(plain.status, sqp::SqpStatus::converged) << plain.message;
  sqp::SqpOptions on = off;
  on.watchdog_iterations = 1;
  on.watchdog_trigger = 0;
  const sqp::SqpResult watched = sqp::solve_sqp(nlp, on);
  ASSERT_EQ(watched.status, sqp::SqpStatus::converged) << watched.message;
  EXPECT_EQ(watched.watchdog_starts, 1);
  EXPECT_EQ(watched.watchdog_returns, 1);
  EXPECT_EQ(watched.x, plain.x);
  EXPECT_EQ(watched.lambda, plain.lambda);
  EXPECT_EQ(watched.kkt_error, plain.kkt_error);
}

}  // namespace
