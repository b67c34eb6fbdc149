// The phase machine on a synthetic table and synthetic drive readings (no simulator):
// start-up, the safety checks and their reason codes, the latched Fault and its reset,
// missed replies, stop requests, a lift-off that never comes.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "springbok/fsm/executive.hpp"
#include "springbok/model/actuator.hpp"
#include "springbok/model/config_hash.hpp"
#include "springbok/trajectories/stance_placement.hpp"

namespace springbok::fsm {
namespace {

const model::LegConfig& leg() {
  static const model::LegConfig c = model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");
  return c;
}

constexpr double kCrouch[2] = {-0.9, -1.8};

/// A table that holds the crouch: `stance` stance samples (100 by default), 50 "flight" samples.
struct SyntheticTable {
  std::vector<trajectories::ThrustSample> samples;
  trajectories::ThrustTable table{};
  explicit SyntheticTable(std::uint64_t leg_hash, int stance = 100) : samples(stance + 50) {
    for (auto& s : samples) {
      s = trajectories::ThrustSample{};
      s.q_rad[0] = kCrouch[0];
      s.q_rad[1] = kCrouch[1];
    }
    table = trajectories::ThrustTable{"synthetic_hold", {leg_hash, 0, "test", "", "test"}, 0.001, stance, stance + 50,
                                      samples.data(), 0.3, 2.4, 2.0};
  }
};

class Machine : public ::testing::Test {
 protected:
  Machine()
      : model_(model::Model::from_config(leg(), model::ModelOptions{.rotor_inertia_in_mass_matrix = true})),
        config_(load_executive_config(SPRINGBOK_CONFIG_DIR "/executive.yaml")),
        table_(model::leg_config_hash(leg())) {}

  std::unique_ptr<Executive> make(const trajectories::ThrustTable& t) {
    // The synthetic hold is paired with no landing table: the placement check is waived.
    return std::make_unique<Executive>(model_, config_, t, trajectories::landing_table(), LandingMode::kOptimized,
                                       PlacementCheck::kWaived);
  }

  /// The leg standing still at q with the currents that hold it (statics, vertical
  /// ground force), as a drive would report them.
  Inputs standing(double t, const double q[2], Request r = Request::kNone) {
    model::Data d;
    model::compute_dynamics_terms<double>(model_, model::Vec3(0, q[0], q[1]), model::Vec3::Zero(), d);
    Inputs in{};
    in.time_s = t;
    for (int j = 0; j < 2; ++j) {
      const double tau = d.h[j + 1] - d.kin.J_tip(1, j + 1) * d.h[0];
      in.joints[j] = JointReading{q[j], 0.0, model::current_for_torque<double>(model_, j, tau, 0.0, 0.0), true};
    }
    in.bus_voltage_v = 51.2;
    in.request = r;
    return in;
  }

  /// Ticks from t0 for n ticks standing at the crouch; returns the last outputs.
  Outputs run(Executive& ex, double& t, int n, Request first = Request::kNone) {
    Outputs o{};
    for (int k = 0; k < n; ++k) {
      o = ex.step(standing(t, kCrouch, k == 0 ? first : Request::kNone));
      t += 0.001;
    }
    return o;
  }

  /// Passive -> Settle -> Stance, standing at the crouch all along.
  void to_stance(Executive& ex, double& t) {
    run(ex, t, 1, Request::kStart);
    ASSERT_EQ(ex.phase(), Phase::kSettle);
    run(ex, t, static_cast<int>((config_.settle.duration_s + config_.settle.hold_s) / 0.001) + 2);
    ASSERT_EQ(ex.phase(), Phase::kStance) << to_string(ex.outputs().fault);
  }

  model::Model model_;
  ExecutiveConfig config_;
  SyntheticTable table_;
};

TEST_F(Machine, StartsPassiveDampedAndWaitsForStart) {
  auto ex = make(table_.table);
  double t = 0;
  const Outputs o = run(*ex, t, 50, Request::kJump);
  EXPECT_EQ(o.phase, Phase::kPassive);
  EXPECT_EQ(o.fault, FaultCode::kNone);
  for (const JointCommand& c : o.joints) {
    EXPECT_EQ(c.kp_nm_per_rad, 0.0);
    EXPECT_EQ(c.torque_ff_nm, 0.0);
    EXPECT_EQ(c.kd_nm_s_per_rad, config_.passive_damping_nm_s_per_rad[0]);
  }
  // Nothing holds the leg in Passive: folded onto an end stop, drives unpowered (bus at
  // 0 V), replies missing, it stays Passive; only insane inputs fault there.
  for (int k = 0; k < 20; ++k) {
    Inputs in = standing(t, kCrouch);
    in.joints[1].position_rad = -2.45;
    in.bus_voltage_v = 0.0;
    in.joints[0].fresh = false;
    ex->step(in);
    t += 0.001;
  }
  EXPECT_EQ(ex->phase(), Phase::kPassive) << to_string(ex->outputs().fault);
  Inputs bad = standing(t, kCrouch);
  bad.bus_voltage_v = std::numeric_limits<double>::quiet_NaN();
  ex->step(bad);
  EXPECT_EQ(ex->outputs().fault, FaultCode::kNonFiniteInput);
}

TEST_F(Machine, StartWaitsForAFreshReadingOfBothJoints) {
  // The firmware asks for Start at its first tick, before any drive has answered: the
  // readings are zeros marked not fresh. Settle must start from the measured pose.
  auto ex = make(table_.table);
  double t = 0;
  Inputs unread{};
  unread.time_s = t;
  unread.bus_voltage_v = 51.2;
  unread.request = Request::kStart;
  ex->step(unread);
  t += 0.001;
  EXPECT_EQ(ex->phase(), Phase::kPassive);
  const double measured[2] = {-0.7, -1.5};  // not the table's start pose, not zero
  Inputs knee_only = standing(t, measured);
  knee_only.joints[0] = JointReading{};  // the hip has not answered yet
  ex->step(knee_only);
  t += 0.001;
  EXPECT_EQ(ex->phase(), Phase::kPassive) << "one joint unread";
  const Outputs o = ex->step(standing(t, measured));
  ASSERT_EQ(ex->phase(), Phase::kSettle);
  // The minimum-jerk path starts at the measured pose: half a tick into it the set point
  // has moved by s(0.5 ms / T) ~ 1e-9 of the way to the table's start.
  for (int j = 0; j < 2; ++j) EXPECT_NEAR(o.joints[j].position_rad, measured[j], 1e-6) << "joint " << j;
  // A Stop before the readings come cancels the pending Start.
  auto ex2 = make(table_.table);
  t = 0;
  unread.time_s = t;
  ex2->step(unread);
  t += 0.001;
  Inputs stop = unread;
  stop.time_s = t;
  stop.request = Request::kStop;
  ex2->step(stop);
  t += 0.001;
  run(*ex2, t, 5);
  EXPECT_EQ(ex2->phase(), Phase::kPassive);
}

TEST_F(Machine, SettleHoldsTheStartPoseWithTheStaticTorque) {
  auto ex = make(table_.table);
  double t = 0;
  to_stance(*ex, t);
  const Outputs& o = ex->outputs();
  const Inputs hold = standing(0, kCrouch);
  for (int j = 0; j < 2; ++j) {
    EXPECT_DOUBLE_EQ(o.joints[j].position_rad, kCrouch[j]);
    EXPECT_EQ(o.joints[j].velocity_rad_per_s, 0.0);
    EXPECT_EQ(o.joints[j].kp_nm_per_rad, config_.settle.gains.kp_nm_per_rad[j]);
    // The feed-forward is the torque the standing currents make (drive torque Kt i / eta).
    EXPECT_NEAR(o.joints[j].torque_ff_nm, model::drive_reported_torque_nm(model_, j, hold.joints[j].current_a), 1e-9);
  }
  // Standing still on the synthetic currents, the observer sees the leg's weight.
  EXPECT_NEAR(o.normal_force_n, model_.total_mass_kg * model_.gravity_mps2, 0.5);
  EXPECT_TRUE(o.contact);
}

// The foot placement's timeout: the leg reports a pose whose tip x is off the plan's
// stance and never moves (a foot that stays stuck). After Settle's move and hold the
// executive hops the foot (thrust gains), waits foot_placement.timeout_s, counts the
// timeout and, the foot being loaded (the standing currents), goes on to Stance.
TEST_F(Machine, AFootThatCannotBePlacedTimesOutIntoStanceAndIsCounted) {
  const double off[2] = {kCrouch[0] + 0.1, kCrouch[1]};
  ASSERT_GT(std::abs(trajectories::tip_x_from_hip_m(model_, off) - trajectories::tip_x_from_hip_m(model_, kCrouch)),
            config_.foot_placement.tolerance_m);
  auto ex = make(table_.table);
  double t = 0;
  auto stand = [&](int n, Request first = Request::kNone) {
    for (int k = 0; k < n; ++k, t += 0.001) ex->step(standing(t, off, k == 0 ? first : Request::kNone));
  };
  stand(1, Request::kStart);
  ASSERT_EQ(ex->phase(), Phase::kSettle);
  const int moved = static_cast<int>((config_.settle.duration_s + config_.settle.hold_s) / 0.001);
  stand(moved + 2);
  // The hop: still Settle, on the thrust's gains, counted.
  EXPECT_EQ(ex->phase(), Phase::kSettle);
  EXPECT_EQ(ex->outputs().joints[0].kp_nm_per_rad, config_.thrust.gains.kp_nm_per_rad[0]);
  EXPECT_EQ(ex->outputs().foot_hops, 1u);
  stand(static_cast<int>(config_.foot_placement.timeout_s / 0.001) - 10);
  EXPECT_EQ(ex->phase(), Phase::kSettle);
  EXPECT_EQ(ex->outputs().foot_placement_timeouts, 0u);
  stand(20);
  EXPECT_EQ(ex->phase(), Phase::kStance);
  EXPECT_EQ(ex->outputs().foot_placement_timeouts, 1u);
  EXPECT_EQ(ex->outputs().fault, FaultCode::kNone);
}

// A far hop takes longer: 1.5 rad of knee in foot_placement.hop_blend_s (0.1 s) would command
// 28 rad/s, above the safety's 25 (kCommandOutOfRange); the hop is stretched so that no
// set-point speed exceeds the speed guard's fraction of the rating, and nothing faults.
TEST_F(Machine, AFarFootHopsNoFasterThanTheSpeedGuard) {
  const double off[2] = {kCrouch[0], kCrouch[1] + 1.5};
  auto ex = make(table_.table);
  double t = 0;
  double fastest = 0;
  bool hopped = false;
  for (int k = 0; k < 4000; ++k, t += 0.001) {
    const Outputs& o = ex->step(standing(t, off, k == 0 ? Request::kStart : Request::kNone));
    if (o.joints[0].kp_nm_per_rad != config_.thrust.gains.kp_nm_per_rad[0]) continue;
    hopped = true;
    for (int j = 0; j < 2; ++j) fastest = std::max(fastest, std::abs(o.joints[j].velocity_rad_per_s));
  }
  EXPECT_TRUE(hopped);
  EXPECT_EQ(ex->outputs().fault, FaultCode::kNone) << to_string(ex->outputs().fault);
  EXPECT_LE(fastest, config_.thrust.speed_guard_fraction * model::speed_limit_rad_per_s(model_, 0) + 1e-9);
  EXPECT_GT(fastest, 0.5 * config_.thrust.speed_guard_fraction * model::speed_limit_rad_per_s(model_, 0));
}

// A Stop in Stance parks the leg (docs/executive.md, "The controlled stop"): Park at
// once, commanding the settle gains towards a straighter knee; after the move, the hold
// and the release (readings still: the rest is seen at once) Passive, and the last Park
// tick already had no stiffness and no feed-forward.
TEST_F(Machine, StopInStanceParksThenGoesPassive) {
  auto ex = make(table_.table);
  double t = 0;
  to_stance(*ex, t);
  const Outputs first = run(*ex, t, 1, Request::kStop);
  EXPECT_EQ(first.phase, Phase::kPark);
  EXPECT_EQ(first.joints[1].kp_nm_per_rad, config_.settle.gains.kp_nm_per_rad[1]);
  const auto& p = config_.park;
  const int to_released = static_cast<int>((p.duration_s + p.hold_s + p.release_s) / 0.001);
  Outputs last_park = run(*ex, t, to_released - 2);
  ASSERT_EQ(last_park.phase, Phase::kPark);  // standing readings: the move lasts duration_s, not longer
  EXPECT_LT(std::abs(last_park.joints[1].position_rad), std::abs(kCrouch[1]));  // towards straight
  const int rest = static_cast<int>(config_.braking.rest_hold_s / 0.001) + 5;
  for (int k = 0; k < rest && ex->phase() == Phase::kPark; ++k) last_park = run(*ex, t, 1);
  EXPECT_EQ(ex->phase(), Phase::kPassive);
  for (const JointCommand& c : last_park.joints) {
    EXPECT_EQ(c.kp_nm_per_rad, 0.0);
    EXPECT_EQ(c.torque_ff_nm, 0.0);
  }
}

TEST_F(Machine, ALiftoffThatNeverComesFaultsAtTheTablesLastSample) {
  auto ex = make(table_.table);
  double t = 0;
  to_stance(*ex, t);
  run(*ex, t, 1, Request::kJump);
  ASSERT_EQ(ex->phase(), Phase::kThrust);
  // Standing on the weight: the force never drops below the release threshold.
  run(*ex, t, table_.table.num_samples - 3);
  EXPECT_EQ(ex->phase(), Phase::kThrust);
  run(*ex, t, 2);
  EXPECT_EQ(ex->phase(), Phase::kFault);
  EXPECT_EQ(ex->outputs().fault, FaultCode::kLiftoffNotDetected);
}

TEST_F(Machine, EachSafetyCheckLatchesItsReasonAndFaultIsLeftOnlyByReset) {
  struct Case {
    const char* what;
    void (*spoil)(Inputs&);
    FaultCode expected;
  } cases[] = {
      {"nan position", [](Inputs& in) { in.joints[0].position_rad = std::numeric_limits<double>::quiet_NaN(); },
       FaultCode::kNonFiniteInput},
      {"inf current", [](Inputs& in) { in.joints[1].current_a = std::numeric_limits<double>::infinity(); },
       FaultCode::kNonFiniteInput},
      {"hip at its end stop", [](Inputs& in) { in.joints[0].position_rad = 2.395; }, FaultCode::kPositionLimit},
      {"knee too fast", [](Inputs& in) { in.joints[1].velocity_rad_per_s = -26.0; }, FaultCode::kSpeedLimit},
      {"current beyond the clamp", [](Inputs& in) { in.joints[0].current_a = 53.0; }, FaultCode::kCurrentLimit},
      {"bus sagging", [](Inputs& in) { in.bus_voltage_v = 35.0; }, FaultCode::kBusUnderVoltage},
      {"bus pumped up", [](Inputs& in) { in.bus_voltage_v = 62.0; }, FaultCode::kBusOverVoltage},
      {"time backwards", [](Inputs& in) { in.time_s -= 0.002; }, FaultCode::kTimeNotMonotonic},
      {"loop stalled", [](Inputs& in) { in.time_s += 0.01; }, FaultCode::kTimeNotMonotonic},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    auto ex = make(table_.table);
    double t = 0;
    to_stance(*ex, t);
    Inputs bad = standing(t, kCrouch);
    c.spoil(bad);
    ex->step(bad);
    t += 0.001;
    EXPECT_EQ(ex->phase(), Phase::kFault);
    EXPECT_EQ(ex->outputs().fault, c.expected) << to_string(ex->outputs().fault);
    // Latched: damped joints, no stiffness, no feed-forward, through any request but reset.
    for (Request r : {Request::kNone, Request::kStart, Request::kJump, Request::kStop}) {
      const Outputs o = ex->step(standing(bad.time_s + 0.001 * (1 + static_cast<int>(r)), kCrouch, r));
      EXPECT_EQ(o.phase, Phase::kFault);
      EXPECT_EQ(o.fault, c.expected);
      for (int j = 0; j < 2; ++j) {
        EXPECT_EQ(o.joints[j].kp_nm_per_rad, 0.0);
        EXPECT_EQ(o.joints[j].torque_ff_nm, 0.0);
        EXPECT_EQ(o.joints[j].kd_nm_s_per_rad, config_.fault_damping_nm_s_per_rad[j]);
      }
    }
    const Outputs o = ex->step(standing(bad.time_s + 0.01, kCrouch, Request::kReset));
    EXPECT_EQ(o.phase, Phase::kPassive);
    EXPECT_EQ(o.fault, FaultCode::kNone);
  }
}

TEST_F(Machine, MissedRepliesAreToleratedUpToTheConfiguredRun) {
  const int max_stale = config_.safety.max_stale_ticks;
  auto ex = make(table_.table);
  double t = 0;
  to_stance(*ex, t);
  // One reply in 100 missed, on either joint, over 5 s: never a fault.
  for (int k = 0; k < 5000; ++k) {
    Inputs in = standing(t, kCrouch);
    if (k % 100 == 37) in.joints[k / 100 % 2].fresh = false;
    ex->step(in);
    t += 0.001;
  }
  EXPECT_EQ(ex->phase(), Phase::kStance);
  // max_stale in a row: still fine; one more: kDriveStale.
  for (int k = 0; k < max_stale; ++k) {
    Inputs in = standing(t, kCrouch);
    in.joints[1].fresh = false;
    in.joints[1].position_rad = std::numeric_limits<double>::quiet_NaN();  // a stale slot is not read
    ex->step(in);
    t += 0.001;
  }
  EXPECT_EQ(ex->phase(), Phase::kStance);
  Inputs in = standing(t, kCrouch);
  in.joints[1].fresh = false;
  ex->step(in);
  EXPECT_EQ(ex->phase(), Phase::kFault);
  EXPECT_EQ(ex->outputs().fault, FaultCode::kDriveStale);
}

// The stance holds the start pose only as well as the stuck foot allows: the thrust's
// first set point is where the leg is, not a step to the table (0.05 rad at 3000 Nm/rad
// would be a 150 Nm step); the error fades out by thrust.start_blend_s.
TEST_F(Machine, ThrustStartsFromTheStancesPoseAndBlendsIntoThePlan) {
  auto ex = make(table_.table);
  double t = 0;
  const double off[2] = {kCrouch[0] + 0.05, kCrouch[1] - 0.04};
  ex->step(standing(t, off, Request::kStart));
  t += 0.001;
  while (ex->phase() != Phase::kStance) {
    ASSERT_LT(t, 5.0);
    ex->step(standing(t, off));
    t += 0.001;
  }
  ex->step(standing(t, off, Request::kJump));
  t += 0.001;
  ASSERT_EQ(ex->phase(), Phase::kThrust);
  // The first command samples the blend at the tick's middle, half a tick into 0.1 s:
  // the plan's share there is the min-jerk 10 x^3 at x = 0.005, 1.25e-6.
  for (int j = 0; j < 2; ++j) EXPECT_NEAR(ex->outputs().joints[j].position_rad, off[j], 2e-6 * 0.05);
  const int blend_ticks = static_cast<int>(std::ceil(config_.thrust.start_blend_s / 0.001));
  for (int k = 0; k < blend_ticks; ++k) {
    ex->step(standing(t, off));
    t += 0.001;
  }
  ASSERT_EQ(ex->phase(), Phase::kThrust);
  for (int j = 0; j < 2; ++j) EXPECT_EQ(ex->outputs().joints[j].position_rad, kCrouch[j]);
}

// Above the guard speed, what drives a joint faster (the set point's lead over the joint
// at the coming tick's middle) tapers linearly to zero at the rated speed. The speed
// judged is the one at the end of the held tick: the reading's speed plus the last
// tick's change of it.
TEST_F(Machine, SpeedGuardTapersTheLeadThatDrivesAJointPastItsRating) {
  std::unique_ptr<Executive> ex;
  double t = 0;
  // Each case from a fresh thrust: the synthetic readings (a speed at a standing pose)
  // would otherwise disturb the observer into a lift-off over more than two ticks.
  auto thrust_after_blend = [&] {
    ex = make(table_.table);
    t = 0;
    to_stance(*ex, t);
    run(*ex, t, 1, Request::kJump);
    ASSERT_EQ(ex->phase(), Phase::kThrust);
    run(*ex, t, static_cast<int>(config_.thrust.start_blend_s / 0.001) + 2);  // the blend is over
  };
  const double rated = model::speed_limit_rad_per_s(model_, 1), guard = config_.thrust.speed_guard_fraction * rated;
  auto tick = [&](double speed) -> const Outputs& {
    Inputs in = standing(t, kCrouch);
    in.joints[1].position_rad = kCrouch[1] - 0.05;  // behind the plan, moving towards it
    in.joints[1].velocity_rad_per_s = speed;
    t += 0.001;
    return ex->step(in);
  };
  auto expect_taper = [&](const Outputs& o, double speed, double judged) {
    ASSERT_EQ(o.fault, FaultCode::kNone) << to_string(o.fault);
    const double q_mid = kCrouch[1] - 0.05 + 0.5 * 0.001 * speed;
    const double taper = std::max(0.0, (rated - judged) / (rated - guard));
    EXPECT_NEAR(o.joints[1].position_rad, q_mid + taper * (kCrouch[1] - q_mid), 1e-12) << speed;
    EXPECT_EQ(o.joints[0].position_rad, kCrouch[0]);  // the hip is slow: untouched
  };
  for (const double speed : {0.5 * (guard + rated), rated + 0.5}) {
    thrust_after_blend();
    tick(speed);  // reach the speed; the next tick sees it held (no acceleration)
    expect_taper(tick(speed), speed, speed);
  }
  // Accelerating by 0.4 rad/s per tick from 0.2 below the guard: judged at the tick's
  // end, 0.2 above it.
  thrust_after_blend();
  tick(guard - 0.6);
  expect_taper(tick(guard - 0.2), guard - 0.2, guard + 0.2);
}

// A missed reply holds the joint's speed, so the momentum would miss a tick of
// acceleration: the observer waits for the next full reading and its estimate holds.
TEST_F(Machine, AMissedReplyHoldsTheForceEstimate) {
  auto ex = make(table_.table);
  double t = 0;
  to_stance(*ex, t);
  const double before = ex->outputs().normal_force_n;
  Inputs in = standing(t, kCrouch);
  in.joints[1].fresh = false;
  in.joints[1].current_a += 10.0;  // what a stale reply might say: not used
  ex->step(in);
  t += 0.001;
  EXPECT_EQ(ex->outputs().normal_force_n, before);
  run(*ex, t, 1);  // the next full reading, over two ticks: the weight again
  EXPECT_NEAR(ex->outputs().normal_force_n, model_.total_mass_kg * model_.gravity_mps2, 0.5);
}

// A refused Start latches Fault in the tick that asks for it, before Settle could
// command anything: every output stays limp (no stiffness, no feed-forward).
void expect_limp_refusal(Executive& ex, const std::vector<Outputs>& outs, FaultCode why) {
  EXPECT_EQ(ex.phase(), Phase::kFault);
  EXPECT_EQ(ex.outputs().fault, why);
  for (std::size_t k = 0; k < outs.size(); ++k)
    for (int j = 0; j < 2; ++j) {
      EXPECT_EQ(outs[k].joints[j].kp_nm_per_rad, 0.0) << "tick " << k << " joint " << j;
      EXPECT_EQ(outs[k].joints[j].torque_ff_nm, 0.0) << "tick " << k << " joint " << j;
    }
}

TEST_F(Machine, ATableForAnotherLegIsRefusedAtStart) {
  SyntheticTable other(model::leg_config_hash(leg()) ^ 1);
  auto ex = make(other.table);
  double t = 0;
  std::vector<Outputs> outs;
  for (int k = 0; k < 12; ++k) {
    outs.push_back(ex->step(standing(t, kCrouch, k == 10 ? Request::kStart : Request::kNone)));
    t += 0.001;
    if (k == 9) {
      EXPECT_EQ(ex->phase(), Phase::kPassive);
    }
  }
  expect_limp_refusal(*ex, outs, FaultCode::kTableRefused);
}

// The foot-placement pairing: the synthetic hold's crouch puts the foot where no entry
// of the shipped landing table does, so with the optimised landing (the check required)
// a Start is refused with its own reason. The baseline landing (issue 6's fixed
// comparison) places no foot: it flies a table whose stance outlasts the re-placement
// of the foot (stance_check_replaced_from_s + the window), and refuses a shorter one.
TEST_F(Machine, MismatchedTablesAreRefusedAtStartWithTheirReason) {
  ASSERT_FALSE(trajectories::stance_placement_fits(table_.table, trajectories::landing_table(), model_))
      << trajectories::check_stance_placement(table_.table, trajectories::landing_table(), model_);
  const double replaced_by_s = stance_needed_to_replace_foot_s(config_);
  const int long_stance = static_cast<int>(std::ceil(replaced_by_s / 0.001)) + 10;
  SyntheticTable long_hold(model::leg_config_hash(leg()), long_stance);
  ASSERT_LT(table_.table.stance_samples * table_.table.dt_s, replaced_by_s);
  struct Case {
    LandingMode mode;
    const trajectories::ThrustTable* table;
    bool starts;
  };
  for (const Case c : {Case{LandingMode::kOptimized, &table_.table, false},
                       Case{LandingMode::kBaseline, &table_.table, false},
                       Case{LandingMode::kBaseline, &long_hold.table, true}}) {
    Executive ex(model_, config_, *c.table, trajectories::landing_table(), c.mode, PlacementCheck::kRequired);
    double t = 0;
    std::vector<Outputs> outs;
    for (int k = 0; k < 12; ++k) {
      outs.push_back(ex.step(standing(t, kCrouch, k == 10 ? Request::kStart : Request::kNone)));
      t += 0.001;
    }
    if (c.starts) {
      EXPECT_EQ(ex.phase(), Phase::kSettle);
    } else {
      expect_limp_refusal(ex, outs, FaultCode::kStancePlacementRefused);
    }
  }
}

TEST_F(Machine, ResetReturnsToTheConstructedState) {
  auto ex = make(table_.table);
  using Bytes = std::array<unsigned char, sizeof(Outputs)>;
  auto record = [&] {
    std::vector<Bytes> out;
    for (int k = 0; k < 300; ++k) {
      const Outputs& o = ex->step(standing(0.001 * k, kCrouch, k == 0 ? Request::kStart : Request::kNone));
      Bytes b;
      std::memcpy(b.data(), &o, sizeof o);  // the executive's own bytes, padding included
      out.push_back(b);
    }
    return out;
  };
  const std::vector<Bytes> first = record();
  ex->reset();
  const std::vector<Bytes> second = record();
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t k = 0; k < first.size(); ++k) ASSERT_EQ(first[k], second[k]) << "tick " << k;
}

}  // namespace
}  // namespace springbok::fsm
