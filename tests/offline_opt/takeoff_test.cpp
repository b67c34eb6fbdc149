// The take-off problem's stage functions: exact derivatives against central finite
// differences, and the transcription's exact interval integration.
#include <algorithm>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "ocp_stage_check.hpp"
#include "test_leg.hpp"
#include "springbok/model/leg_config.hpp"
#include "springbok/model/config_hash.hpp"
#include "springbok/offline_opt/table_writer.hpp"
#include "springbok/offline_opt/takeoff_analysis.hpp"
#include "springbok/trajectories/thrust_table.hpp"

namespace springbok::offline_opt {
namespace {

TakeoffSettings settings() { return load_takeoff_settings(SPRINGBOK_CONFIG_DIR "/takeoff.yaml"); }

// Central differences with h = 1e-6 on variables of order one (the solver's scaled
// variables): truncation ~h^2 |f'''| and rounding ~1e-16 |f| / h leave ~1e-8 absolute
// on entries up to ~1e2; 1e-6 relative to the largest entry separates right from wrong.
constexpr double kStep = 1e-6;
constexpr double kRelTol = 1e-6;

TEST(TakeoffOcp, DerivativesMatchFiniteDifferencesOnEveryKindOfStage) {
  const model::Model m = testing::shipped_leg();
  const TakeoffSettings s = settings();
  TakeoffOcp ocp(m, s, 6, 4);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  for (int stage : {0, 3, 5, 6, 9, 10}) {  // first, stance, last stance, first flight, flight, apex
    const auto dim = ocp.dimensions(stage);
    const int nx = dim.states, nu = dim.controls, np = kTakeoffNp;
    Eigen::VectorXd x(nx), u(nu), p(np);
    ocp.initial_guess(stage, x, u);
    ocp.initial_parameters(p);
    for (int i = 0; i < nx; ++i) x[i] += jitter(rng);
    for (int i = 0; i < nu; ++i) u[i] += jitter(rng);
    for (int i = 0; i < np; ++i) p[i] += 0.1 * jitter(rng);
    x[4] = 0.8, x[5] = -1.1;  // joint speeds 8 and -11 rad/s: friction's tanh off its plateau... and on it
    testing::expect_stage_derivatives_match_differences(ocp, stage, x, u, p, rng, kStep, kRelTol);
  }
}

// The transition integrates constant jerk exactly: two half steps equal one step.
TEST(TakeoffTranscription, IntervalIntegrationIsExactForConstantJerk) {
  Eigen::Matrix<double, kTakeoffNx, 1> x;
  x << 0.5, 0.3, -0.2, 1.0, -2.0, 3.0, 10.0, -20.0, 5.0, 15.0, 200.0;
  Eigen::Matrix<double, kTakeoffNu, 1> u;
  u << 1e3, -2e3, 5e2, 1e4, -3e4;
  const auto full = integrate_interval<double>(x, u, 0.008);
  const auto half = integrate_interval<double>(integrate_interval<double>(x, u, 0.004), u, 0.004);
  EXPECT_LE((full - half).cwiseAbs().maxCoeff(), 1e-12);
}

// The thrust table's samples of a refined trajectory whose flight step is not the
// stance step (the refined problem's free flight step): every stance node is a sample
// as it is, the flight is the exact between-node trajectory at every multiple of the
// stance step, up to the last one before the apex, with no force.
TEST(ThrustTableSamples, TheFlightIsReSampledAtTheStanceStepFromTheExactTrajectory) {
  TakeoffTrajectory t;
  t.stance_intervals = 5;
  t.dt_stance_s = 0.001;
  t.dt_flight_s = 0.00107;  // 12 flight intervals: 12.84 ms, so the apex falls between samples
  Eigen::Matrix<double, kTakeoffNx, 1> x;
  x << 0.5, 0.3, -0.2, 0.0, 0.0, 0.0, 10.0, -20.0, 5.0, 15.0, 200.0;
  for (int k = 0; k < 5 + 12; ++k) {
    Eigen::Matrix<double, kTakeoffNu, 1> u;
    u << 1e3 * (k % 3 - 1), -2e3 + 100 * k, 5e2, k < 5 ? 1e4 : 0.0, k < 4 ? -3e4 : k == 4 ? -(x[10] / 0.001) : 0.0;
    if (k == 4) u[3] = -x[9] / 0.001;  // the force reaches zero at lift-off
    t.x.push_back(x);
    t.u.push_back(u);
    x = integrate_interval<double>(x, u, t.step_of(k));
  }
  t.x.push_back(x);
  t.u.push_back(Eigen::Matrix<double, kTakeoffNu, 1>::Zero());
  const TakeoffTrajectory s = thrust_table_samples(t);
  EXPECT_EQ(s.stance_intervals, 5);
  EXPECT_EQ(s.dt_stance_s, 0.001);
  EXPECT_EQ(s.dt_flight_s, 0.001);
  ASSERT_EQ(s.intervals(), 5 + 12);  // floor(12.84 ms / 1 ms) flight samples after the lift-off
  for (int k = 0; k <= 5; ++k) EXPECT_EQ(s.x[k], t.x[k]) << "stance node " << k;
  for (int k = 6; k <= s.intervals(); ++k) {
    Eigen::Matrix<double, kTakeoffNx, 1> exact = t.state_at(k * 0.001);
    exact.segment<2>(9).setZero();
    EXPECT_LE((s.x[k] - exact).cwiseAbs().maxCoeff(), 1e-12) << "sample " << k;
  }
  const double apex_s = t.time_of(t.intervals());
  EXPECT_LE(s.time_of(s.intervals()), apex_s);
  EXPECT_GT(s.time_of(s.intervals()) + 0.001, apex_s);
}

// A solution that violates a constraint or bound by more than kMaxTableViolation at its
// nodes never becomes a table.
TEST(ThrustTableSamples, ASolutionAboveTheViolationLimitIsRefused) {
  TakeoffAnalysis a;
  a.max_constraint_violation = kMaxTableViolation;
  EXPECT_EQ(table_refusal(a), "");
  a.max_constraint_violation = 2 * kMaxTableViolation;
  EXPECT_NE(table_refusal(a).find("violates"), std::string::npos);
  TakeoffTrajectory t;
  EXPECT_THROW(thrust_table_source("x", testing::shipped_leg(), t, a, {}), std::invalid_argument);
}

}  // namespace
}  // namespace springbok::offline_opt

namespace springbok::offline_opt {
namespace {

// The coarse problem (100 intervals, free phase durations) solved by Ipopt: the jump
// clears 0.40 m with the leg extended, the current limit is active at take-off as in
// the paper's Fig. 9, and nothing is violated at the nodes.
TEST(TakeoffCoarse, IpoptReachesTheHeightWithTheCurrentLimitActive) {
  const model::Model m = testing::shipped_leg();
  const TakeoffSettings s = settings();
  TakeoffOcp ocp(m, s, s.stance_intervals, s.flight_intervals);
  const TakeoffSolveReport r = solve_takeoff_problem(ocp, SolverChoice::kIpopt, s, nullptr);
  ASSERT_TRUE(r.converged) << r.status;
  const TakeoffAnalysis a = analyse_takeoff(m, ocp, r);
  EXPECT_GE(a.apex_tip_height_m, 0.40);
  EXPECT_GE(a.apex_hip_to_tip_m, s.apex_min_extension * m.leg_length_m() - 1e-6);
  // Ipopt's tol 1e-6 on the scaled problem: the active current bound is met to that.
  EXPECT_GE(a.peak_iq_a, 49.95);
  EXPECT_LE(a.peak_iq_a, 50.0 + 1e-3);
  EXPECT_LE(a.max_limit_violation, 1e-6);
  // Equalities (the guide force in N among them) are met to Ipopt's tol 1e-6 on its
  // gradient-scaled problem; unscaled that is ~1e-5 for rows with gradients ~10.
  EXPECT_LE(a.max_constraint_violation, 1e-5);
  EXPECT_LE(a.peak_speed_radps, s.speed_limit_rad_per_s + 1e-6);
  // The trajectory starts at rest with the tip on the ground and ends at the apex.
  EXPECT_EQ(r.trajectory.x[0].segment<3>(3).norm(), 0.0);
  EXPECT_NEAR(node_quantities<double>(m, 0.6, r.trajectory.x[0])[kTipHeight], 0.0, 1e-6);
  EXPECT_NEAR(node_quantities<double>(m, 0.6, r.trajectory.x.back())[kComVelZ], 0.0, 1e-5);
}

}  // namespace
}  // namespace springbok::offline_opt

namespace springbok::offline_opt {
namespace {

// One TakeoffOcp solved again after other solves (as sqp_bench's rows and the pipeline
// do) repeats its first answer bit for bit: the problem object keeps no state between
// solves. Small instance (tests/offline_opt/takeoff_ci.yaml): seconds per solve.
TEST(TakeoffOcp, ASolveRepeatsBitForBitAfterOtherSolvesOfTheSameObject) {
  const model::Model m = testing::shipped_leg();
  const TakeoffSettings s = load_takeoff_settings(SPRINGBOK_SOURCE_DIR "/tests/offline_opt/takeoff_ci.yaml");
  TakeoffOcp ocp(m, s, s.stance_intervals, s.flight_intervals);
  auto solve = [&](SolverChoice solver, SqpBackend backend) {
    OcpSolveOptions o;
    o.tolerance = s.tolerance;
    o.max_iterations = s.max_iterations;
    o.backend = backend;
    return solve_ocp(ocp, solver, o);
  };
  const OcpSolveReport sparse = solve(SolverChoice::kSqp, SqpBackend::kSparse);
  const OcpSolveReport ipopt = solve(SolverChoice::kIpopt, SqpBackend::kSparse);
  solve(SolverChoice::kSqp, SqpBackend::kRiccati);  // whatever it reaches, it must leave nothing behind
  for (const auto& [first, again] : {std::pair{sparse, solve(SolverChoice::kSqp, SqpBackend::kSparse)},
                                     std::pair{ipopt, solve(SolverChoice::kIpopt, SqpBackend::kSparse)}}) {
    SCOPED_TRACE(first.status + " / " + again.status);
    EXPECT_EQ(first.status, again.status);
    EXPECT_EQ(first.iterations, again.iterations);
    EXPECT_EQ(first.objective, again.objective);  // the same arithmetic from the same start
    ASSERT_EQ(first.z.size(), again.z.size());
    EXPECT_EQ((first.z - again.z).cwiseAbs().maxCoeff(), 0.0);
  }
}

}  // namespace
}  // namespace springbok::offline_opt

namespace springbok::offline_opt {
namespace {

// Every shipped thrust table starts with the tip at config/takeoff.yaml's stance tip x
// (model/'s kinematics on the first sample, the start pose the pairing check with the
// landing table reads) and holds it until the lift-off sample. 1e-5 m: the refined
// solve meets the start-pose equality to its tolerance (violations <= 2e-6 in solver
// units, metres for this row) and the velocity-held stance drifts by ~1e-8 m; the
// foot placement itself is about centimetres (landing entries +0.005..+0.05 m before).
TEST(ThrustTables, ShippedTablesHoldTheTipAtTheStanceTipX) {
  const model::Model m = testing::shipped_leg();
  const double tip_x = settings().stance_tip_x_from_hip_m;
  ASSERT_FALSE(trajectories::thrust_tables().empty());
  for (const trajectories::ThrustTable* t : trajectories::thrust_tables()) {
    SCOPED_TRACE(t->name);
    for (const int i : {0, t->stance_samples / 2, t->stance_samples}) {
      const trajectories::ThrustSample& s = t->samples[i];
      model::Kinematics k;
      model::forward_kinematics<double>(m, model::Vec3(s.z_base_m, s.q_rad[0], s.q_rad[1]), model::Vec3::Zero(), k);
      EXPECT_NEAR(k.tip[0] - k.hip[0], tip_x, 1e-5) << "sample " << i;
    }
  }
}

// Every shipped thrust table was made from the committed config/takeoff.yaml and leg: a
// change to either without `make thrust-tables` shows here, as the landing table's
// ShippedTableMatchesTheShippedProblem does for landing.yaml. A family member's hash
// includes its target apex, which its name carries as `make thrust-tables` writes it
// (apex_0p35: --apex-tip-height 0.35).
TEST(ThrustTables, ShippedTablesMatchTheShippedProblem) {
  const std::uint64_t leg_hash = model::leg_config_hash(model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml"));
  ASSERT_FALSE(trajectories::thrust_tables().empty());
  for (const trajectories::ThrustTable* t : trajectories::thrust_tables()) {
    SCOPED_TRACE(t->name);
    TakeoffSettings s = settings();
    const std::string name = t->name;
    if (name.rfind("apex_", 0) == 0) {
      std::string height = name.substr(5);
      std::replace(height.begin(), height.end(), 'p', '.');
      s.target_apex_tip_height_m = std::stod(height);
    } else {
      ASSERT_EQ(name, "max_height") << "a table this test cannot map to its problem";
    }
    EXPECT_EQ(t->provenance.problem_hash, takeoff_settings_hash(s)) << "regenerate with `make thrust-tables`";
    EXPECT_EQ(t->provenance.leg_config_hash, leg_hash);
  }
}

}  // namespace
}  // namespace springbok::offline_opt
