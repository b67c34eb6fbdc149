// Optimal-control problems on the Riccati path, checked against closed forms, Ipopt
// (on the OcpAsNlp adapter) and the general sparse-LDL' path of the same SQP.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <numbers>

#include "springbok/solver_ipopt/ipopt_adapter.hpp"
#include "springbok/problem_suite/problem_suite.hpp"
#include "springbok/solver/sqp.hpp"
#include "sqp_test_util.hpp"

namespace sqp = springbok::solver;
namespace suite = springbok::solver::suite;

namespace {

using springbok::testing::options_from_environment;
using springbok::testing::relative_error;

struct Solutions {
  sqp::SqpResult riccati, sparse;
  sqp::IpoptResult ipopt;
};

// The same OCP by all three routes; each must converge.
Solutions solve_three_ways(sqp::OcpProblem& ocp) {
  Solutions s;
  s.riccati = sqp::solve_sqp(ocp, options_from_environment());
  sqp::OcpAsNlp nlp(ocp);
  s.sparse = sqp::solve_sqp(nlp, options_from_environment());
  // Ipopt's objective at tol 1e-6 can be off by ~1e-6 relative when many bounds are
  // active (barrier terms); the reference is solved tighter.
  sqp::IpoptOptions reference;
  reference.tolerance = 1e-8;
  s.ipopt = sqp::solve_with_ipopt(nlp, reference);
  EXPECT_EQ(s.riccati.status, sqp::SqpStatus::converged) << ocp.name() << ": " << s.riccati.message;
  EXPECT_EQ(s.sparse.status, sqp::SqpStatus::converged) << ocp.name() << ": " << s.sparse.message;
  EXPECT_TRUE(s.ipopt.converged) << ocp.name() << ": " << s.ipopt.message;
  EXPECT_LE(relative_error(s.riccati.objective, s.ipopt.objective), 1e-6) << s.riccati.objective << " vs Ipopt " << s.ipopt.objective;
  EXPECT_LE(relative_error(s.sparse.objective, s.riccati.objective), 1e-8);
  // Both linear-algebra paths compute the same steps, hence the same iterates.
  EXPECT_EQ(s.riccati.iterations, s.sparse.iterations);
  EXPECT_LE(s.riccati.iterations, s.ipopt.iterations);
  return s;
}

TEST(DoubleIntegrator, MatchesDiscreteClosedFormWithInactiveBounds) {
  const int N = 200;
  auto ocp = suite::make_double_integrator(N, 100.0);
  const Solutions s = solve_three_ways(*ocp);
  EXPECT_LE(relative_error(s.riccati.objective, suite::double_integrator_discrete_optimum(N)), 1e-7);
  // The continuous answer u = 6 - 12 t, J = 6; ZOH with N = 200 is within O(dt^2).
  EXPECT_NEAR(s.riccati.objective, 6.0, 6.0 * 10.0 / (N * N));
}

TEST(DoubleIntegrator, MatchesSaturatedClosedFormWithActiveBounds) {
  const int N = 200;
  const double u_max = 4.5;
  auto ocp = suite::make_double_integrator(N, u_max);
  const Solutions s = solve_three_ways(*ocp);
  // Controls stay within bounds and saturate at the start.
  const auto& x = s.riccati.x;
  EXPECT_NEAR(x[2], u_max, 1e-6);
  EXPECT_NEAR(std::abs(x[2]), u_max, 1e-6);
  // Discretisation of the kink costs O(dt): 1e-3 relative at N = 200.
  EXPECT_LE(relative_error(s.riccati.objective, suite::double_integrator_continuous_optimum(u_max)), 1e-3);
}

TEST(PendulumSwingUp, AgreesWithIpoptOnHundredStages) {
  auto ocp = suite::make_pendulum_swing_up(100);
  const Solutions s = solve_three_ways(*ocp);
  // Terminal state: upright and at rest.
  const sqp::OcpLayout layout(*ocp);
  const int xN = layout.stages.back().x_offset;
  EXPECT_NEAR(s.riccati.x[xN], std::numbers::pi, 1e-8);
  EXPECT_NEAR(s.riccati.x[xN + 1], 0.0, 1e-8);
  EXPECT_LE(s.riccati.constraint_violation, 1e-6);
  // |u| <= 6 < m g l: the torque limit holds, and the pendulum must swing (theta < 0 first).
  double u_peak = 0.0, theta_min = 0.0;
  for (const auto& st : layout.stages) {
    theta_min = std::min(theta_min, s.riccati.x[st.x_offset]);
    if (st.nu > 0) u_peak = std::max(u_peak, std::abs(s.riccati.x[st.x_offset + st.nx]));
  }
  EXPECT_LE(u_peak, 6.0 + 1e-6);
  EXPECT_LT(theta_min, -0.1);
}

TEST(MinTimeDoubleIntegrator, FreeFinalTimeMatchesBangCoastBang) {
  // Accelerate at 1 to v_max, coast, brake: T = 2 v_max + (1 - v_max^2) / v_max.
  const int N = 100;
  const double v_max = 0.8;
  auto ocp = suite::make_min_time_double_integrator(N, v_max, 0.0);
  const Solutions s = solve_three_ways(*ocp);
  const double T = s.riccati.x[s.riccati.x.size() - 1];
  const double T_continuous = 2.0 * v_max + (1.0 - v_max * v_max) / v_max;
  EXPECT_NEAR(s.riccati.objective, T, 1e-9);  // the cost is T itself
  // The grid cannot place the switches exactly: T is above the continuous optimum by O(dt).
  EXPECT_GE(T, T_continuous - 1e-9);
  EXPECT_LE(T, T_continuous + 4.0 * T_continuous / N);
}

TEST(MinTimeDoubleIntegrator, WarmStartFromSolutionConvergesImmediately) {
  auto ocp = suite::make_min_time_double_integrator(100, 0.8, 0.1);
  sqp::OcpModel model(*ocp);
  sqp::SqpSolver solver(model, options_from_environment());
  const sqp::SqpResult cold = solver.solve();
  ASSERT_EQ(cold.status, sqp::SqpStatus::converged);
  const Eigen::VectorXd x = cold.x, lambda = cold.lambda, z = cold.z;
  const sqp::SqpResult& warm = solver.solve({&x, &lambda, &z});
  EXPECT_EQ(warm.status, sqp::SqpStatus::converged);
  EXPECT_LE(warm.iterations, 1);
  EXPECT_NEAR(warm.objective, cold.objective, 1e-9);
}

}  // namespace
