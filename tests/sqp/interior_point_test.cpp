// The interior point's components on small hand-built problems whose behaviour is
// known: the filter's acceptance, the barrier rule, the second-order correction
// (Maratos' example), the inertia correction (nonconvex objectives, on the sparse and
// on the Riccati backend), the restoration phase (Waechter & Biegler's example, which
// ends at a minimiser of the violation as Ipopt's solve does; a locally infeasible
// problem) and crossed bounds. Then the Hock-Schittkowski suite and the OCPs against Ipopt.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <sstream>

#include "springbok/problem_suite/problem_suite.hpp"
#include "springbok/solver/interior_point.hpp"
#include "springbok/solver_ipopt/ipopt_adapter.hpp"
#include "sqp_test_util.hpp"

namespace sqp = springbok::solver;

// suite::PrintTo (readable case names) is hs_test.cpp's, in the same test binary.
namespace {

using springbok::testing::relative_error;

sqp::IpOptions ip_options() {
  sqp::IpOptions o;
  if (std::getenv("SQP_LOG")) o.log = &std::cerr;
  return o;
}

// A small NLP given by dense functions: f, its gradient, g, its Jacobian (row major) and
// the Hessian of sigma f + lambda'g (full; the lower triangle is passed on).
struct DenseNlp final : sqp::Nlp {
  int n = 0, m = 0;
  Eigen::VectorXd x_lo, x_hi, g_lo, g_hi, x0;
  std::function<double(const Eigen::VectorXd&)> f;
  std::function<Eigen::VectorXd(const Eigen::VectorXd&)> grad, g;
  std::function<Eigen::MatrixXd(const Eigen::VectorXd&)> jac;
  std::function<Eigen::MatrixXd(const Eigen::VectorXd&, double, const Eigen::VectorXd&)> hess;

  int num_variables() const override { return n; }
  int num_constraints() const override { return m; }
  void bounds(sqp::Vec xl, sqp::Vec xu, sqp::Vec gl, sqp::Vec gu) const override {
    xl = x_lo;
    xu = x_hi;
    gl = g_lo;
    gu = g_hi;
  }
  void initial_point(sqp::Vec x) const override { x = x0; }
  void jacobian_structure(std::vector<int>& rows, std::vector<int>& cols) const override {
    rows.clear(), cols.clear();
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) rows.push_back(i), cols.push_back(j);
  }
  void hessian_structure(std::vector<int>& rows, std::vector<int>& cols) const override {
    rows.clear(), cols.clear();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) rows.push_back(i), cols.push_back(j);
  }
  bool objective(sqp::ConstVec x, double& value) override { return value = f(x), true; }
  bool gradient(sqp::ConstVec x, sqp::Vec out) override { return out = grad(x), true; }
  bool constraints(sqp::ConstVec x, sqp::Vec out) override { return out = g(x), true; }
  bool jacobian(sqp::ConstVec x, sqp::Vec values) override {
    const Eigen::MatrixXd J = jac(x);
    for (int i = 0, k = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) values[k++] = J(i, j);
    return true;
  }
  bool hessian(sqp::ConstVec x, double sigma, sqp::ConstVec lambda, sqp::Vec values) override {
    const Eigen::MatrixXd H = hess(x, sigma, lambda);
    for (int i = 0, k = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) values[k++] = H(i, j);
    return true;
  }
};

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  int i = 0;
  for (double e : v) out[i++] = e;
  return out;
}

sqp::IpResult solve_ip(sqp::Nlp& nlp, const sqp::IpOptions& options = ip_options()) {
  sqp::GeneralModel model(nlp);
  sqp::InteriorPointSolver solver(model, options);
  return solver.solve();
}

TEST(IpFilter, RejectsWhatAnEntryDominatesWithItsMargins) {
  sqp::Filter filter;
  EXPECT_TRUE(filter.acceptable(1.0, 5.0));
  filter.add(1.0, 5.0);  // blocks theta >= 1 - 1e-5 and phi >= 5 - 1e-8 together
  EXPECT_FALSE(filter.acceptable(1.0, 5.0));
  EXPECT_FALSE(filter.acceptable(2.0, 6.0));
  EXPECT_FALSE(filter.acceptable(0.999995, 5.0 - 5e-9));  // inside both margins
  EXPECT_TRUE(filter.acceptable(0.99998, 6.0));           // less violation by more than the margin
  EXPECT_TRUE(filter.acceptable(2.0, 5.0 - 2e-8));        // lower merit by more than the margin
  filter.add(0.5, 4.0);  // dominates the first entry, which is dropped
  EXPECT_EQ(filter.size(), 1u);
  EXPECT_FALSE(filter.acceptable(0.8, 4.5));
  filter.reset();
  EXPECT_TRUE(filter.acceptable(0.8, 4.5));
}

TEST(IpBarrier, MonotoneRuleIsSuperlinearAndStopsAtATenthOfTheTolerance) {
  const sqp::BarrierRule rule;
  EXPECT_DOUBLE_EQ(rule.next(0.1, 1e-8), 0.02);            // kappa_mu mu while mu^1.5 is larger
  EXPECT_DOUBLE_EQ(rule.next(1e-4, 1e-8), 1e-6);           // mu^1.5 once smaller
  EXPECT_DOUBLE_EQ(rule.next(1e-8, 1e-6), 1e-7);           // floor tol / 10
  EXPECT_TRUE(rule.barrier_problem_solved(0.9, 0.1));      // error <= 10 mu
  EXPECT_FALSE(rule.barrier_problem_solved(1.1, 0.1));
}

// min (x - 2)^2 + (y - 1/2)^2, x, y in [0, 1]: the bound x <= 1 is active at the
// optimum (1, 1/2) with z = 2. The barrier parameter must fall to (near) tol / 10 for the
// complementarity to meet the tolerance.
TEST(IpBarrier, TheBarrierFallsUntilTheBoundIsMetWithItsMultiplier) {
  DenseNlp nlp;
  nlp.n = 2;
  nlp.x_lo = vec({0, 0});
  nlp.x_hi = vec({1, 1});
  nlp.x0 = vec({0.5, 0.5});
  nlp.f = [](const Eigen::VectorXd& x) { return std::pow(x[0] - 2, 2) + std::pow(x[1] - 0.5, 2); };
  nlp.grad = [](const Eigen::VectorXd& x) { return vec({2 * (x[0] - 2), 2 * (x[1] - 0.5)}); };
  nlp.g = [](const Eigen::VectorXd&) { return Eigen::VectorXd(0); };
  nlp.jac = [](const Eigen::VectorXd&) { return Eigen::MatrixXd(0, 2); };
  nlp.hess = [](const Eigen::VectorXd&, double s, const Eigen::VectorXd&) { return Eigen::MatrixXd(2 * s * Eigen::MatrixXd::Identity(2, 2)); };
  nlp.g_lo.resize(0), nlp.g_hi.resize(0);
  const sqp::IpResult r = solve_ip(nlp);
  ASSERT_EQ(r.status, sqp::SqpStatus::converged) << r.message;
  EXPECT_NEAR(r.x[0], 1.0, 1e-6);  // distance to the bound ~ mu / z
  EXPECT_NEAR(r.x[1], 0.5, 1e-6);
  EXPECT_NEAR(r.z[0], 2.0, 1e-5);  // z_U of x <= 1: -grad f
  EXPECT_LE(r.mu, 1e-6);
  EXPECT_LT(r.mu, ip_options().mu_init);
}

// Maratos' example (Nocedal & Wright, 15.4): min 2(x^2 + y^2 - 1) - x on the unit circle.
// Near the solution (1, 0) full Newton steps raise both the violation and the
// objective, so the filter rejects them; the second-order correction restores the
// fast local convergence.
DenseNlp maratos() {
  DenseNlp nlp;
  nlp.n = 2;
  nlp.m = 1;
  nlp.x_lo = vec({-sqp::kInfinity, -sqp::kInfinity});
  nlp.x_hi = vec({sqp::kInfinity, sqp::kInfinity});
  nlp.g_lo = vec({0});
  nlp.g_hi = vec({0});
  nlp.x0 = vec({std::cos(0.3), std::sin(0.3)});
  nlp.f = [](const Eigen::VectorXd& x) { return 2 * (x.squaredNorm() - 1) - x[0]; };
  nlp.grad = [](const Eigen::VectorXd& x) { return vec({4 * x[0] - 1, 4 * x[1]}); };
  nlp.g = [](const Eigen::VectorXd& x) { return vec({x.squaredNorm() - 1}); };
  nlp.jac = [](const Eigen::VectorXd& x) { return Eigen::MatrixXd(2 * x.transpose()); };
  nlp.hess = [](const Eigen::VectorXd&, double s, const Eigen::VectorXd& l) {
    return Eigen::MatrixXd((4 * s + 2 * l[0]) * Eigen::MatrixXd::Identity(2, 2));
  };
  return nlp;
}

TEST(IpSecondOrderCorrection, RescuesTheMaratosStep) {
  DenseNlp with = maratos(), without = maratos();
  const sqp::IpResult r = solve_ip(with);
  ASSERT_EQ(r.status, sqp::SqpStatus::converged) << r.message;
  EXPECT_NEAR(r.x[0], 1.0, 1e-7);
  EXPECT_NEAR(r.x[1], 0.0, 1e-7);
  EXPECT_GE(r.second_order_corrections, 1);
  sqp::IpOptions o = ip_options();
  o.second_order_correction = false;
  const sqp::IpResult plain = solve_ip(without, o);
  ASSERT_EQ(plain.status, sqp::SqpStatus::converged) << plain.message;
  EXPECT_EQ(plain.second_order_corrections, 0);
  EXPECT_GT(plain.iterations, r.iterations);  // the cut steps the correction avoids
}

// min x^2 - y^2 with y in [-1, 2]: the Hessian is indefinite, the local minimum is
// (0, 2) (f = -4), the stationary point (0, 0) a saddle. Without the inertia
// correction the Newton step heads for the saddle.
TEST(IpInertiaCorrection, ANonconvexObjectiveIsRegularisedAndReachesTheMinimum) {
  DenseNlp nlp;
  nlp.n = 2;
  nlp.x_lo = vec({-sqp::kInfinity, -1});
  nlp.x_hi = vec({sqp::kInfinity, 2});
  nlp.x0 = vec({1.0, 0.2});
  nlp.g_lo.resize(0), nlp.g_hi.resize(0);
  nlp.f = [](const Eigen::VectorXd& x) { return x[0] * x[0] - x[1] * x[1]; };
  nlp.grad = [](const Eigen::VectorXd& x) { return vec({2 * x[0], -2 * x[1]}); };
  nlp.g = [](const Eigen::VectorXd&) { return Eigen::VectorXd(0); };
  nlp.jac = [](const Eigen::VectorXd&) { return Eigen::MatrixXd(0, 2); };
  nlp.hess = [](const Eigen::VectorXd&, double s, const Eigen::VectorXd&) {
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(2, 2);
    H(0, 0) = 2 * s, H(1, 1) = -2 * s;
    return H;
  };
  const sqp::IpResult r = solve_ip(nlp);
  ASSERT_EQ(r.status, sqp::SqpStatus::converged) << r.message;
  EXPECT_GE(r.regularised_iterations, 1);
  EXPECT_GT(r.factorizations, r.iterations);  // each correction is one more factorisation
  EXPECT_NEAR(r.x[1], 2.0, 1e-6);
  EXPECT_NEAR(r.objective, -4.0, 1e-6);
}

// The same on the Riccati backend: x_{k+1} = x_k + u_k, x_0 = 0, |x_k| <= 1, cost
// sum 1/2 u_k^2 - x_N^2. Reaching x_N = +-1 costs 1/(2N) and gains 1, so the minima are
// x_N = +-1; the start x = 0.1 k / N heads for +1. The Riccati recursion reports the
// indefinite cost-to-go (its P_0 / reduced control Hessians are not positive definite).
class ConcaveTerminalOcp final : public sqp::OcpProblem {
 public:
  int num_stages() const override { return 4; }
  sqp::StageDimensions dimensions(int k) const override { return {1, k < 4 ? 1 : 0, 0}; }
  void stage_bounds(int k, sqp::Vec xl, sqp::Vec xu, sqp::Vec ul, sqp::Vec uu, sqp::Vec, sqp::Vec) const override {
    xl[0] = k == 0 ? 0.0 : -1.0;
    xu[0] = k == 0 ? 0.0 : 1.0;
    if (k < 4) ul[0] = -sqp::kInfinity, uu[0] = sqp::kInfinity;
  }
  void initial_guess(int k, sqp::Vec x, sqp::Vec u) const override {
    x[0] = 0.1 * k / 4.0;
    if (k < 4) u[0] = 0.025;
  }
  bool evaluate(int k, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec, double& cost, sqp::Vec next, sqp::Vec) override {
    cost = k < 4 ? 0.5 * u[0] * u[0] : -x[0] * x[0];
    if (k < 4) next[0] = x[0] + u[0];
    return true;
  }
  bool evaluate_derivatives(int k, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec, sqp::Vec grad, sqp::Mat dyn,
                            sqp::Mat) override {
    if (k < 4) {
      grad << 0.0, u[0];
      dyn << 1.0, 1.0;
    } else {
      grad << -2 * x[0];
    }
    return true;
  }
  bool evaluate_hessian(int k, sqp::ConstVec, sqp::ConstVec, sqp::ConstVec, double w, sqp::ConstVec, sqp::ConstVec,
                        sqp::Mat hessian) override {
    hessian.setZero();
    if (k < 4)
      hessian(1, 1) = w;
    else
      hessian(0, 0) = -2 * w;
    return true;
  }
};

TEST(IpInertiaCorrection, TheRiccatiRecursionRevealsAnIndefiniteOcpAndAgreesWithIpopt) {
  ConcaveTerminalOcp ocp;
  sqp::OcpModel riccati(ocp);
  sqp::InteriorPointSolver on_riccati(riccati, ip_options());
  const sqp::IpResult r = on_riccati.solve();
  ASSERT_EQ(r.status, sqp::SqpStatus::converged) << r.message;
  EXPECT_GE(r.regularised_iterations, 1);
  EXPECT_NEAR(r.x[riccati.num_variables() - 1], 1.0, 1e-6);  // x_N
  sqp::OcpAsNlp nlp(ocp);
  const sqp::IpResult sparse = solve_ip(nlp);
  ASSERT_EQ(sparse.status, sqp::SqpStatus::converged) << sparse.message;
  EXPECT_GE(sparse.regularised_iterations, 1);
  sqp::IpoptOptions io;
  io.tolerance = 1e-9;
  const sqp::IpoptResult ipopt = sqp::solve_with_ipopt(nlp, io);
  ASSERT_TRUE(ipopt.converged);
  EXPECT_LE(relative_error(r.objective, ipopt.objective), 1e-6);
  EXPECT_LE(relative_error(sparse.objective, ipopt.objective), 1e-6);
}

// Waechter & Biegler's example (2000): min x1 s.t. x1^2 - x2 - 1 = 0, x1 - x3 - 1/2 = 0,
// x2, x3 >= 0 from (-2, 1, 1). The iterates are drawn to (-1, 0, 0), a local minimiser
// of the l1 violation (with x2 = x3 = 0 it is 1.5 - x1 - x1^2 on [-1, 1/2], rising from
// x1 = -1, and 1/2 - x1 below): there the line search fails, the restoration phase
// converges to that minimiser, and the solve ends "infeasible", as Ipopt's does.
TEST(IpRestoration, EndsAtTheWaechterBieglerMinimiserOfTheViolationAsIpopt) {
  DenseNlp nlp;
  nlp.n = 3;
  nlp.m = 2;
  nlp.x_lo = vec({-sqp::kInfinity, 0, 0});
  nlp.x_hi = vec({sqp::kInfinity, sqp::kInfinity, sqp::kInfinity});
  nlp.g_lo = vec({0, 0});
  nlp.g_hi = vec({0, 0});
  nlp.x0 = vec({-2, 1, 1});
  nlp.f = [](const Eigen::VectorXd& x) { return x[0]; };
  nlp.grad = [](const Eigen::VectorXd&) { return vec({1, 0, 0}); };
  nlp.g = [](const Eigen::VectorXd& x) { return vec({x[0] * x[0] - x[1] - 1, x[0] - x[2] - 0.5}); };
  nlp.jac = [](const Eigen::VectorXd& x) {
    Eigen::MatrixXd J(2, 3);
    J << 2 * x[0], -1, 0, 1, 0, -1;
    return J;
  };
  nlp.hess = [](const Eigen::VectorXd&, double, const Eigen::VectorXd& l) {
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, 3);
    H(0, 0) = 2 * l[0];
    return H;
  };
  const sqp::IpResult r = solve_ip(nlp);
  EXPECT_EQ(r.status, sqp::SqpStatus::infeasible) << r.message;
  EXPECT_GE(r.restorations, 1);
  // To the restoration's proximity term (1e-4 |x - x_R|^2) and its barrier.
  EXPECT_NEAR(r.x[0], -1.0, 1e-3);
  EXPECT_NEAR(r.x[1], 0.0, 1e-3);
  EXPECT_NEAR(r.x[2], 0.0, 1e-3);
  const sqp::IpoptResult ipopt = sqp::solve_with_ipopt(nlp);
  EXPECT_EQ(ipopt.status_code, 2) << ipopt.message;  // Ipopt::Infeasible_Problem_Detected
  EXPECT_NEAR(ipopt.x[0], -1.0, 1e-3);
}

// x^2 + 1 <= 0 has no solution; the violation x^2 + 1 is stationary at x = 0 only.
TEST(IpRestoration, ReportsInfeasibleOnlyAtAStationaryPointOfTheViolation) {
  DenseNlp nlp;
  nlp.n = 1;
  nlp.m = 1;
  nlp.x_lo = vec({-sqp::kInfinity});
  nlp.x_hi = vec({sqp::kInfinity});
  nlp.g_lo = vec({-sqp::kInfinity});
  nlp.g_hi = vec({0});
  nlp.x0 = vec({3.0});
  nlp.f = [](const Eigen::VectorXd& x) { return x[0]; };
  nlp.grad = [](const Eigen::VectorXd&) { return vec({1}); };
  nlp.g = [](const Eigen::VectorXd& x) { return vec({x[0] * x[0] + 1}); };
  nlp.jac = [](const Eigen::VectorXd& x) { return Eigen::MatrixXd(Eigen::MatrixXd::Constant(1, 1, 2 * x[0])); };
  nlp.hess = [](const Eigen::VectorXd&, double, const Eigen::VectorXd& l) {
    return Eigen::MatrixXd(Eigen::MatrixXd::Constant(1, 1, 2 * l[0]));
  };
  const sqp::IpResult r = solve_ip(nlp);
  EXPECT_EQ(r.status, sqp::SqpStatus::infeasible) << r.message;
  EXPECT_GE(r.restorations, 1);
  // d/dx (x^2 + 1) = 2x: stationary to the restoration's proximity term (1e-4 |x - x_R|)
  EXPECT_LE(std::abs(r.x[0]), 1e-3);
}

TEST(IpBadInput, CrossedBoundsAreAnImmediateClearError) {
  DenseNlp nlp = maratos();
  nlp.x_lo = vec({1.0, -sqp::kInfinity});
  nlp.x_hi = vec({0.5, sqp::kInfinity});
  const sqp::IpResult r = solve_ip(nlp);
  EXPECT_EQ(r.status, sqp::SqpStatus::invalid_problem);
  EXPECT_NE(r.message.find("lower bound 1 above upper bound 0.5"), std::string::npos) << r.message;
  EXPECT_EQ(r.iterations, 0);
}

class IpHockSchittkowski : public ::testing::TestWithParam<sqp::suite::HsCase> {};

TEST_P(IpHockSchittkowski, ReachesPublishedOptimum) {
  const auto& c = GetParam();
  auto nlp = c.make();
  const sqp::IpResult r = solve_ip(*nlp);
  EXPECT_EQ(r.status, sqp::SqpStatus::converged) << c.name << ": " << r.message;
  EXPECT_LE(r.kkt_error, 1e-6);
  EXPECT_LE(relative_error(r.objective, c.optimum), 1e-6) << c.name << " f = " << r.objective << " published " << c.optimum;
}

INSTANTIATE_TEST_SUITE_P(Suite, IpHockSchittkowski, ::testing::ValuesIn(sqp::suite::hock_schittkowski()),
                         [](const auto& info) { return info.param.name; });

// The OCPs by the interior point on the Riccati backend against Ipopt.
// Both at KKT tolerance 1e-8: the objectives then agree to ~1e-8 relative, well inside
// the 1e-6 asked of the tables' solves.
void expect_ocp_agrees_with_ipopt(sqp::OcpProblem& ocp) {
  sqp::OcpModel model(ocp);
  sqp::IpOptions o = ip_options();
  o.tolerance = 1e-8;
  sqp::InteriorPointSolver solver(model, o);
  const sqp::IpResult r = solver.solve();
  ASSERT_EQ(r.status, sqp::SqpStatus::converged) << ocp.name() << ": " << r.message;
  sqp::OcpAsNlp nlp(ocp);
  sqp::IpoptOptions io;
  io.tolerance = 1e-8;
  const sqp::IpoptResult ipopt = sqp::solve_with_ipopt(nlp, io);
  ASSERT_TRUE(ipopt.converged) << ipopt.message;
  EXPECT_LE(relative_error(r.objective, ipopt.objective), 1e-6) << ocp.name() << " " << r.objective << " vs " << ipopt.objective;
}

TEST(IpOcp, DoubleIntegratorOnTheRiccatiBackendAgreesWithIpopt) {
  auto ocp = sqp::suite::make_double_integrator(200, 4.5);
  expect_ocp_agrees_with_ipopt(*ocp);
}

TEST(IpOcp, PendulumSwingUpOnTheRiccatiBackendAgreesWithIpopt) {
  auto ocp = sqp::suite::make_pendulum_swing_up(100);
  expect_ocp_agrees_with_ipopt(*ocp);
}

TEST(IpOcp, MinimumTimeOnTheRiccatiBackendAgreesWithIpopt) {
  auto ocp = sqp::suite::make_min_time_double_integrator(100, 0.8, 0.0);
  expect_ocp_agrees_with_ipopt(*ocp);
}

}  // namespace
