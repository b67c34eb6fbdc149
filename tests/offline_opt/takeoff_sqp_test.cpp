// The coarse take-off problem (100 intervals, free phase durations) solved by our SQP
// from the pipeline's infeasible guess (stance, then a ballistic flight). It used to
// stop at the first QP on the Riccati backend; on the sparse backend it reaches a
// higher jump than Ipopt's optimum, but only at the acceptable level (docs/sqp.md,
// known gaps): the regularisation stays near 1e-2 and the last digits come slowly.
#include <gtest/gtest.h>

#include "test_leg.hpp"
#include "springbok/offline_opt/takeoff_analysis.hpp"

namespace springbok::offline_opt {
namespace {

// Ipopt 3.11.9 on the identical NLP, tol 1e-6: 192 iterations (the Ipopt test in
// takeoff_test.cpp solves it; one solve per problem keeps this test short).
constexpr double kIpoptObjective = -0.549993;

TEST(TakeoffCoarse, SqpReachesAtLeastIpoptsHeight) {
  const model::Model m = testing::shipped_leg();
  const TakeoffSettings s = load_takeoff_settings(SPRINGBOK_CONFIG_DIR "/takeoff.yaml");
  TakeoffOcp ocp(m, s, s.stance_intervals, s.flight_intervals);
  const TakeoffSolveReport r = solve_takeoff_problem(ocp, SolverChoice::kSqp, s, nullptr);
  ASSERT_TRUE(r.converged || r.status.rfind("acceptable", 0) == 0) << r.status;
  EXPECT_LE(r.iterations, 250);
  EXPECT_LE(r.objective, kIpoptObjective);
  const TakeoffAnalysis a = analyse_takeoff(m, ocp, r);
  EXPECT_GE(a.apex_tip_height_m, 0.40);
  EXPECT_GE(a.peak_iq_a, 49.95);
  EXPECT_LE(a.max_constraint_violation, 1e-4);
}

}  // namespace
}  // namespace springbok::offline_opt
