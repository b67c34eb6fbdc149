// The stage evaluations both solvers use, checked against each other to the last bit:
// OcpProblem::evaluate_derivatives_and_hessian (the SQP's one pass per accepted
// iterate) against evaluate_derivatives + evaluate_hessian (Ipopt's callbacks), and
// OcpAsNlp's shared passes (f with g, grad f with the Jacobian, cached on x) against
// fresh evaluations. Equal bits, not a tolerance: a speed-up of the evaluation must not
// move either solver's path (docs/sqp.md, Evaluation).
#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "test_leg.hpp"

#include "springbok/offline_opt/landing.hpp"
#include "springbok/problem_suite/problem_suite.hpp"
#include "springbok/offline_opt/takeoff.hpp"

namespace springbok::offline_opt {
namespace {

// A point near the initial guess (off it, so no derivative is trivially zero) and
// multipliers of both signs.
void perturbed_start(sqp::OcpAsNlp& nlp, Eigen::VectorXd& x, Eigen::VectorXd& lambda, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  x.resize(nlp.num_variables());
  nlp.initial_point(x);
  for (int i = 0; i < x.size(); ++i) x[i] += 1e-3 * u(rng);
  lambda.resize(nlp.num_constraints());
  for (int i = 0; i < lambda.size(); ++i) lambda[i] = u(rng);
}

void expect_combined_pass_equals_the_two_calls(sqp::OcpProblem& ocp, unsigned seed) {
  sqp::OcpAsNlp nlp(ocp);
  Eigen::VectorXd x, lambda;
  perturbed_start(nlp, x, lambda, seed);
  const sqp::OcpLayout& L = nlp.layout();
  const int np = L.num_parameters;
  double largest_hessian_entry = 0.0;
  for (int k = 0; k <= ocp.num_stages(); ++k) {
    const auto& s = L.stages[k];
    const int nw = s.nx + s.nu + np;
    const auto xk = x.segment(s.x_offset, s.nx), uk = x.segment(s.x_offset + s.nx, s.nu), p = x.tail(np);
    const Eigen::VectorXd dyn_w = -lambda.segment(s.d_offset, s.nx_next), path_w = lambda.segment(s.g_offset, s.ng);
    Eigen::VectorXd g1(nw), g2(nw);
    Eigen::MatrixXd F1(s.nx_next, nw), F2(s.nx_next, nw), C1(s.ng, nw), C2(s.ng, nw), H1(nw, nw), H2(nw, nw);
    ASSERT_TRUE(ocp.evaluate_derivatives(k, xk, uk, p, g1, F1, C1)) << ocp.name() << " stage " << k;
    ASSERT_TRUE(ocp.evaluate_hessian(k, xk, uk, p, 0.7, dyn_w, path_w, H1)) << ocp.name() << " stage " << k;
    ASSERT_TRUE(ocp.evaluate_derivatives_and_hessian(k, xk, uk, p, 0.7, dyn_w, path_w, g2, F2, C2, H2))
        << ocp.name() << " stage " << k;
    EXPECT_TRUE(g1 == g2 && F1 == F2 && C1 == C2 && H1 == H2) << ocp.name() << " stage " << k;
    largest_hessian_entry = std::max(largest_hessian_entry, H2.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(largest_hessian_entry, 0.0) << ocp.name() << ": zero Hessians check nothing";
}

void expect_shared_passes_equal_fresh_ones(const std::function<std::unique_ptr<sqp::OcpProblem>()>& make, unsigned seed) {
  auto ocp = make();
  sqp::OcpAsNlp nlp(*ocp);
  Eigen::VectorXd x, lambda;
  perturbed_start(nlp, x, lambda, seed);
  Eigen::VectorXd x2 = x;
  x2[0] += 1e-6;
  std::vector<int> rows, cols;
  nlp.jacobian_structure(rows, cols);
  const int n = nlp.num_variables(), m = nlp.num_constraints(), nnz = static_cast<int>(rows.size());
  // Cached: f, g, grad f, J at x (each pair shares a pass), then at x2, then at x again.
  double f_a = 0, f_b = 0;
  Eigen::VectorXd g_a(m), grad_a(n), jac_a(nnz), g_b(m), grad_b(n), jac_b(nnz);
  for (const Eigen::VectorXd* at : {&x, &x2, &x}) {
    ASSERT_TRUE(nlp.constraints(*at, g_a) && nlp.objective(*at, f_a) && nlp.jacobian(*at, jac_a) && nlp.gradient(*at, grad_a));
  }
  // Fresh: a new OcpAsNlp on a new problem, each function called once at x.
  auto fresh_ocp = make();
  sqp::OcpAsNlp fresh(*fresh_ocp);
  ASSERT_TRUE(fresh.objective(x, f_b));
  sqp::OcpAsNlp fresh2(*fresh_ocp);
  ASSERT_TRUE(fresh2.constraints(x, g_b));
  sqp::OcpAsNlp fresh3(*fresh_ocp);
  ASSERT_TRUE(fresh3.gradient(x, grad_b));
  sqp::OcpAsNlp fresh4(*fresh_ocp);
  ASSERT_TRUE(fresh4.jacobian(x, jac_b));
  EXPECT_EQ(f_a, f_b) << ocp->name();
  EXPECT_TRUE(g_a == g_b && grad_a == grad_b && jac_a == jac_b) << ocp->name();
  // And the values at x2 were not served from x's cache.
  Eigen::VectorXd g_x2(m);
  ASSERT_TRUE(nlp.constraints(x2, g_x2));
  EXPECT_FALSE(g_x2 == g_a) << ocp->name();
}

model::Model leg() { return testing::shipped_leg(); }
model::Model landing_leg() { return testing::shipped_leg(/*rotor_inertia_in_mass_matrix=*/true); }

TEST(OcpEvaluation, TheCombinedPassEqualsDerivativesAndHessianBitForBit) {
  const model::Model m = leg();
  const TakeoffSettings ts = load_takeoff_settings(SPRINGBOK_CONFIG_DIR "/takeoff.yaml");
  TakeoffOcp takeoff(m, ts, ts.stance_intervals, ts.flight_intervals);
  expect_combined_pass_equals_the_two_calls(takeoff, 1);
  const model::Model ml = landing_leg();
  const LandingSettings ls = load_landing_settings(SPRINGBOK_CONFIG_DIR "/landing.yaml");
  LandingOcp landing(ml, ls, 2.7);
  expect_combined_pass_equals_the_two_calls(landing, 2);
  expect_combined_pass_equals_the_two_calls(*sqp::suite::make_pendulum_swing_up(20), 3);
  expect_combined_pass_equals_the_two_calls(*sqp::suite::make_min_time_double_integrator(20, 0.8, 0.1), 4);
}

TEST(OcpEvaluation, SharedPassesOfOcpAsNlpEqualFreshEvaluations) {
  const model::Model m = leg();
  const TakeoffSettings ts = load_takeoff_settings(SPRINGBOK_CONFIG_DIR "/takeoff.yaml");
  expect_shared_passes_equal_fresh_ones(
      [&] { return std::make_unique<TakeoffOcp>(m, ts, ts.stance_intervals, ts.flight_intervals); }, 5);
  expect_shared_passes_equal_fresh_ones([] { return sqp::suite::make_min_time_double_integrator(20, 0.8, 0.1); }, 6);
}

}  // namespace
}  // namespace springbok::offline_opt
