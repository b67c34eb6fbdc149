// The coarse take-off problem (100 intervals, free phase durations) solved by our SQP
// and by Ipopt from the pipeline's infeasible guess (stance, then a ballistic flight):
// the issue asks for the same optimum, 1e-6 relative.
#include <cmath>

#include <gtest/gtest.h>

#include "test_leg.hpp"
#include "springbok/offline_opt/takeoff_analysis.hpp"

namespace springbok::offline_opt {
namespace {

// Our SQP on its Riccati backend (the pipeline's): 74 iterations where Ipopt takes 165
// (docs/takeoff.md).
TEST(TakeoffCoarse, SqpReachesIpoptsOptimum) {
  const model::Model m = testing::shipped_leg();
  const TakeoffSettings s = load_takeoff_settings(SPRINGBOK_CONFIG_DIR "/takeoff.yaml");
  TakeoffOcp ocp(m, s, s.stance_intervals, s.flight_intervals);
  // The reference at tol 1e-8: at Ipopt's 1e-6 its objective is still 1.1e-5 relative
  // above the optimum (measured -0.4942115 vs -0.4942171), ours at 1e-6 is within 3e-7.
  TakeoffSettings reference = s;
  reference.tolerance = 1e-8;
  const TakeoffSolveReport ipopt = solve_takeoff_problem(ocp, SolverChoice::kIpopt, reference, nullptr);
  ASSERT_TRUE(ipopt.converged) << ipopt.status;
  const TakeoffSolveReport r = solve_takeoff_problem(ocp, SolverChoice::kSqp, s, nullptr);
  ASSERT_TRUE(r.converged) << r.status;
  EXPECT_LE(r.iterations, 79);  // the paper's coarse budget
  // The agreement: the same optimum, 1e-6 relative.
  EXPECT_NEAR(r.objective, ipopt.objective, 1e-6 * std::abs(ipopt.objective));
  const TakeoffAnalysis a = analyse_takeoff(m, ocp, r);
  EXPECT_GE(a.apex_tip_height_m, 0.40);
  EXPECT_GE(a.peak_iq_a, 49.95);
  EXPECT_LE(a.max_constraint_violation, 1e-4);
}

}  // namespace
}  // namespace springbok::offline_opt
