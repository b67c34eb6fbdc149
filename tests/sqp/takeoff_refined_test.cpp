// The take-off's refined re-solve (issue 5's pipeline, CI-sized: tests/offline_opt/
// takeoff_ci.yaml, 20 + 14 coarse intervals re-sampled at 5 ms) by our SQP on its
// Riccati backend, warm-started from the coarse optimum as the pipeline does.
//
// Why the refined problem leaves the flight step free (TakeoffOcp::parameter_bounds,
// kRefinedFlightStepRange): on a fully fixed grid the flight lasts the re-sampled whole
// number of steps, and the apex row (vertical CoM velocity zero at the last node) then
// fixes the take-off velocity the stance must reach. The coarse optimum is the highest
// jump the drive and joint limits allow, so a rounded flight duration asks for a
// take-off the limits cannot give: every linearised QP is infeasible (the Farkas
// certificate: the flight's base-velocity dynamics rows, the fixed flight step, the knee
// position bound in the counter-movement and the knee speed bound at lift-off;
// docs/sqp.md): our SQP ends with status infeasible (checked below, on the problem
// with the flight step pinned) and Ipopt reaches its iteration limit. With the flight
// step free within +-10 % (the stance stays on the fixed grid that the thrust table
// samples) both solve it.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "springbok/offline_opt/ocp_solve.hpp"
#include "springbok/offline_opt/takeoff.hpp"
#include "test_leg.hpp"

namespace springbok::offline_opt {
namespace {

// The refined problem with the flight step (parameter 1) pinned to the grid step, as
// the pipeline had it before; everything else is the take-off problem's own.
class FixedFlightStep final : public sqp::ForwardingOcp {
 public:
  explicit FixedFlightStep(TakeoffOcp& ocp) : ForwardingOcp(ocp), ocp_(ocp) {}
  std::string name() const override { return ocp_.name() + " (fixed flight step)"; }
  void parameter_bounds(sqp::Vec p_lo, sqp::Vec p_hi) const override {
    ocp_.parameter_bounds(p_lo, p_hi);
    p_lo[1] = p_hi[1] = ocp_.fixed_step_s() / kTakeoffScale[kTakeoffNx + kTakeoffNu];
  }
  void initial_parameters(sqp::Vec p) const override {
    ocp_.initial_parameters(p);
    p[1] = ocp_.fixed_step_s() / kTakeoffScale[kTakeoffNx + kTakeoffNu];
  }

 private:
  TakeoffOcp& ocp_;
};

TEST(TakeoffRefined, SqpConvergesOnTheCiInstanceWithAFreeFlightStep) {
  const model::Model m = testing::shipped_leg();
  const TakeoffSettings s = load_takeoff_settings(SPRINGBOK_SOURCE_DIR "/tests/offline_opt/takeoff_ci.yaml");
  TakeoffOcp coarse(m, s, s.stance_intervals, s.flight_intervals);
  const TakeoffSolveReport c = solve_takeoff_problem(coarse, SolverChoice::kSqp, s, nullptr);
  ASSERT_TRUE(c.acceptable) << c.status;  // the pipeline's condition for refining

  TakeoffTrajectory guess = c.trajectory.resampled(s.refined_dt_s);
  make_stance_force_consistent(m, guess);
  TakeoffOcp refined(m, s, guess.stance_intervals, guess.intervals() - guess.stance_intervals, s.refined_dt_s);
  refined.set_initial_trajectory(guess);
  const TakeoffMultipliers warm = map_takeoff_multipliers(coarse, c, refined);
  FixedFlightStep fixed_grid_problem(refined);

  OcpSolveOptions o;
  o.tolerance = s.tolerance;
  o.max_iterations = s.max_iterations;
  o.warm_lambda = &warm.lambda;
  o.warm_bound_multipliers = &warm.bound;
  // On the fully fixed grid the same warm start ends with a clear "infeasible" (the
  // restoration phase cannot remove the violation), never a silent success.
  const OcpSolveReport fixed_grid = solve_ocp(fixed_grid_problem, SolverChoice::kSqp, o);
  EXPECT_FALSE(fixed_grid.acceptable) << fixed_grid.status;
  EXPECT_NE(fixed_grid.status.find("infeasible"), std::string::npos) << fixed_grid.status;

  const OcpSolveReport ours = solve_ocp(refined, SolverChoice::kSqp, o);
  ASSERT_TRUE(ours.converged) << ours.status;
  // Issue 5's budget for coarse + refined (the paper's 79 + 48).
  EXPECT_LE(c.iterations + ours.iterations, 127);

  // Ipopt on the same problem from the same primal-dual warm start, at tol 1e-8 so that
  // its objective is the optimum to well below the 1e-6 the issue compares at.
  OcpSolveOptions reference = o;
  reference.tolerance = 1e-8;
  const OcpSolveReport ipopt = solve_ocp(refined, SolverChoice::kIpopt, reference);
  ASSERT_TRUE(ipopt.converged) << ipopt.status;
  EXPECT_NEAR(ours.objective, ipopt.objective, 1e-6 * std::abs(ipopt.objective));

  // The stance stays on the fixed grid (the thrust table's samples); only the flight
  // step moved, and within its range.
  const sqp::OcpLayout layout(refined);
  const double dt_scale = kTakeoffScale[kTakeoffNx + kTakeoffNu];
  EXPECT_DOUBLE_EQ(ours.z[layout.p_offset] * dt_scale, s.refined_dt_s);
  const double flight_step_s = ours.z[layout.p_offset + 1] * dt_scale;
  EXPECT_GE(flight_step_s, (1 - kRefinedFlightStepRange) * s.refined_dt_s * (1 - 1e-12));
  EXPECT_LE(flight_step_s, (1 + kRefinedFlightStepRange) * s.refined_dt_s * (1 + 1e-12));
}

}  // namespace
}  // namespace springbok::offline_opt
