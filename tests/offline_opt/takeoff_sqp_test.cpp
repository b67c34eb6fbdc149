// The coarse take-off problem (100 intervals, free phase durations) solved by our SQP
// and by Ipopt from the pipeline's infeasible guess (stance, then a ballistic flight):
// the issue asks for the same optimum to 1e-6 relative, or a better local one documented.
#include <cmath>

#include <gtest/gtest.h>

#include "test_leg.hpp"
#include "springbok/offline_opt/takeoff_analysis.hpp"

namespace springbok::offline_opt {
namespace {

// Our SQP on its Riccati backend (the pipeline's) against Ipopt on the same coarse
// problem. With the stance tip x held (8571a90) the two reach different local optima
// from the crouched guess (docs/sqp.md, docs/takeoff.md): ours the higher jump. So the
// check is the optimum's, not a shared path's: ours at least as high as Ipopt's, and
// confirmed by Ipopt itself, which warm-started at ours stays there. The paper's coarse
// budget of 79 iterations is not met (106 at 8571a90; issue 5's note): asserted here is
// issue 4's rule, no more iterations than Ipopt.
TEST(TakeoffCoarse, SqpReachesALocalOptimumAtLeastAsHighAsIpoptsAndIpoptConfirmsIt) {
  const model::Model m = testing::shipped_leg();
  const TakeoffSettings s = load_takeoff_settings(SPRINGBOK_CONFIG_DIR "/takeoff.yaml");
  TakeoffOcp ocp(m, s, s.stance_intervals, s.flight_intervals);
  // The reference at tol 1e-8: at Ipopt's 1e-6 its objective is still ~1e-5 relative
  // above its optimum (measured on the problem of 3a9acfd), ours at 1e-6 within 3e-7.
  TakeoffSettings reference = s;
  reference.tolerance = 1e-8;
  const TakeoffSolveReport ipopt = solve_takeoff_problem(ocp, SolverChoice::kIpopt, reference, nullptr);
  ASSERT_TRUE(ipopt.converged) << ipopt.status;
  const TakeoffSolveReport r = solve_takeoff_problem(ocp, SolverChoice::kSqp, s, nullptr);
  ASSERT_TRUE(r.converged) << r.status;
  EXPECT_LE(r.iterations, ipopt.iterations);
  // The objective is minus the apex height (scaled): ours no worse than Ipopt's to the
  // issue's 1e-6 relative agreement.
  EXPECT_LE(r.objective, ipopt.objective + 1e-6 * std::abs(ipopt.objective));
  // Ipopt warm-started at our primal and dual point: a cold start from our primal alone
  // re-enters the barrier at mu 0.1 and may leave for a neighbouring optimum (with MUMPS'
  // AMD ordering it went on to -0.49173), which says nothing about our point's KKT.
  TakeoffOcp from_ours(m, s, s.stance_intervals, s.flight_intervals);
  from_ours.set_initial_trajectory(r.trajectory);
  const TakeoffSolveReport confirm =
      solve_takeoff_problem(from_ours, SolverChoice::kIpopt, reference, nullptr, &r.lambda, &r.bound_multipliers);
  ASSERT_TRUE(confirm.converged) << confirm.status;
  EXPECT_NEAR(confirm.objective, r.objective, 1e-6 * std::abs(r.objective));
  const TakeoffAnalysis a = analyse_takeoff(m, ocp, r);
  EXPECT_GE(a.apex_tip_height_m, 0.40);
  EXPECT_GE(a.peak_iq_a, 49.95);
  EXPECT_LE(a.max_constraint_violation, 1e-4);
}

}  // namespace
}  // namespace springbok::offline_opt
