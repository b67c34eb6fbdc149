// The executive in the simulator (software in the loop): cyclic jumps on a thrust table
// recorded from the simulated leg itself, with missed drive replies, and the
// bit-identical replay of the recorded inputs. The synthetic table is a feasible jump,
// not the optimised one: these tests check the machine, not the jump's performance.
#include <cstring>
#include <stdexcept>

#include <gtest/gtest.h>

#include "executive_sim.hpp"
#include "springbok/sim/cyclic.hpp"
#include "springbok/sim/sim_config.hpp"
#include "springbok/trajectories/stance_placement.hpp"

namespace springbok::fsm {
namespace {

const model::LegConfig& leg() {
  static const model::LegConfig c = model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");
  return c;
}
const sim::SimConfig& sim_config() {
  static const sim::SimConfig c = sim::load_sim_config(SPRINGBOK_CONFIG_DIR "/sim.yaml");
  return c;
}
const testing::RecordedTable& push_table() {
  static const auto t = testing::record_push_table(leg(), sim_config());
  return *t;
}
ExecutiveConfig cyclic_config() {
  ExecutiveConfig c = load_executive_config(SPRINGBOK_CONFIG_DIR "/executive.yaml");
  c.stance.mode = StanceMode::kCyclic;
  return c;
}

struct CyclicRun {
  sim::RunResult result;
  std::vector<Inputs> inputs;
  std::vector<std::array<unsigned char, sizeof(Outputs)>> output_bytes;
  std::vector<Outputs> outputs;  ///< per tick, inputs[k] -> outputs[k]
  Outputs last{};
};

// The executive's phase at simulated time t (the tick at or before t).
Phase phase_at(const CyclicRun& run, double t) {
  std::size_t k = 0;
  while (k + 1 < run.inputs.size() && run.inputs[k + 1].time_s <= t) ++k;
  return run.outputs[k].phase;
}

// Two jumps from a pose away from the table's start: Settle, then the cycle twice.
CyclicRun run_cyclic(LandingMode mode, bool drop_replies) {
  sim::LegSimulator simulator(leg(), sim_config());
  Executive ex(simulator.model(), cyclic_config(), push_table().table, trajectories::landing_table(), mode,
               PlacementCheck::kWaived);  // a recorded push, paired with no landing table
  testing::ExecutiveController ctl(ex);
  // One reply in 100 missed, the joints in turn (the campaign's rate).
  if (drop_replies) ctl.drop_reply = [](long k, int j) { return k % 100 == 50 && (k / 100) % 2 == j; };
  sim::RunOptions opt;
  opt.stop_when_settled = false;
  opt.record_log = false;
  CyclicRun run;
  run.result = simulator.run(testing::standing_state(simulator.model(), {-0.6, -1.2}), ctl, 7.3, opt);
  run.inputs = ctl.inputs;
  run.output_bytes = ctl.output_bytes;
  run.outputs = ctl.outputs;
  run.last = ctl.outputs.back();
  return run;
}

TEST(ExecutiveSim, CyclicJumpsWithMissedRepliesCompleteWithoutFault) {
  ASSERT_GT(push_table().table.num_samples, 0) << "the push did not lift off";
  for (LandingMode mode : {LandingMode::kOptimized, LandingMode::kBaseline}) {
    SCOPED_TRACE(mode == LandingMode::kOptimized ? "optimized" : "baseline");
    const CyclicRun run = run_cyclic(mode, true);
    EXPECT_EQ(run.result.termination, sim::Termination::kDuration) << sim::to_string(run.result.termination);
    EXPECT_EQ(run.last.fault, FaultCode::kNone) << to_string(run.last.fault);
    EXPECT_EQ(run.last.jumps_completed, 2u);
    EXPECT_EQ(run.result.end_stop_hits, 0);
    // Landings: touchdowns after more than 50 ms in the air (the simulator also reports
    // sub-millisecond lift-off/touchdown chatter as the extended leg leaves). Two, so
    // no bounce: the landing impedance holds the leg down. The recorded push's stance is
    // not the start pose's nor the landing's (tip x 3-12 cm apart), so Settle and Recover
    // hop the foot across: lift-offs in those phases are the hops, not jumps.
    int landings = 0;
    double last_liftoff = -1;
    bool liftoff_in_a_hop = false;
    for (const sim::Event& e : run.result.events) {
      if (e.kind == sim::EventKind::kLiftoff) {
        last_liftoff = e.time_s;
        const Phase p = phase_at(run, e.time_s);
        liftoff_in_a_hop = p == Phase::kSettle || p == Phase::kRecover;
      }
      if (e.kind == sim::EventKind::kTouchdown && last_liftoff >= 0 && e.time_s - last_liftoff > 0.05 &&
          !liftoff_in_a_hop)
        ++landings;
    }
    EXPECT_EQ(landings, 2);
    // Settle's hop and one after the first landing (the run ends in the second's Recover).
    EXPECT_GE(run.last.foot_hops, 2u);
    EXPECT_EQ(run.last.foot_placement_timeouts, 0u);
  }
}

TEST(ExecutiveSim, AStopInFlightFinishesTheJumpThenParksAndGoesPassive) {
  sim::LegSimulator simulator(leg(), sim_config());
  Executive ex(simulator.model(), cyclic_config(), push_table().table, trajectories::landing_table(),
               LandingMode::kOptimized, PlacementCheck::kWaived);  // a recorded push, paired with no landing table
  testing::ExecutiveController ctl(ex);
  bool stop_sent = false;
  ctl.request_at = [&](double t) {
    if (t == 0.0) return Request::kStart;
    if (!stop_sent && ex.phase() == Phase::kFlight) {
      stop_sent = true;
      return Request::kStop;
    }
    return Request::kNone;
  };
  sim::RunOptions opt;
  opt.stop_when_settled = false;
  opt.record_log = false;
  // The jump's end by ~4 s, then the park (move >= 1.5 s, hold, release, rest): 9 s.
  simulator.run(testing::standing_state(simulator.model(), {-0.6, -1.2}), ctl, 9.0, opt);
  ASSERT_TRUE(stop_sent);
  const Outputs& o = ctl.outputs.back();
  EXPECT_EQ(o.phase, Phase::kPassive);
  EXPECT_EQ(o.fault, FaultCode::kNone);
  EXPECT_EQ(o.jumps_completed, 1u);  // landed, braked and recovered before stopping
  bool recovered = false, hopped_in_recover = false, parked = false;
  for (const Outputs& x : ctl.outputs) {
    recovered |= x.phase == Phase::kRecover;
    parked |= x.phase == Phase::kPark;
    // No foot hop (thrust gains) after the Stop: the hop prepares a jump that is not coming.
    hopped_in_recover |= x.phase == Phase::kRecover && x.joints[0].kp_nm_per_rad == cyclic_config().thrust.gains.kp_nm_per_rad[0];
  }
  EXPECT_TRUE(recovered);
  EXPECT_TRUE(parked);
  EXPECT_FALSE(hopped_in_recover);
}

TEST(ExecutiveSim, ReplayOfTheRecordedInputsIsBitIdentical) {
  const CyclicRun run = run_cyclic(LandingMode::kOptimized, true);
  ASSERT_GT(run.inputs.size(), 7000u);
  Executive fresh(model::Model::from_config(leg()), cyclic_config(), push_table().table, trajectories::landing_table(),
                  LandingMode::kOptimized, PlacementCheck::kWaived);
  for (std::size_t k = 0; k < run.inputs.size(); ++k) {
    const Outputs& o = fresh.step(run.inputs[k]);
    ASSERT_EQ(std::memcmp(&o, run.output_bytes[k].data(), sizeof(Outputs)), 0) << "tick " << k;
  }
  EXPECT_EQ(fresh.outputs().jumps_completed, 2u);
}

}  // namespace
}  // namespace springbok::fsm

namespace springbok::fsm {
namespace {

// `jumps` cycles of the compiled max_height table with the baseline landing, logs kept.
sim::CyclicResult baseline_cycles(const ExecutiveConfig& cfg, int jumps) {
  const trajectories::ThrustTable* table = trajectories::find_thrust_table("max_height");
  if (!table) throw std::runtime_error("no compiled thrust table max_height");
  sim::CyclicSpec spec;
  spec.jumps = jumps;
  spec.landing = LandingMode::kBaseline;
  spec.keep_logs = true;
  return sim::run_cyclic(leg(), sim_config(), leg(), cfg, *table, trajectories::landing_table(), spec);
}

// The stance check on a real stance loss: the baseline landing leaves the foot ~0.17 m
// from where the compiled table's start pose has it, and the start blend lifts the foot
// across (true force 0 for ~0.1 s). Armed from the thrust's start whatever the foot
// (tolerance 1 m, which also keeps Recover from hopping the foot to the plan's stance
// first), the check must abort that thrust into Braking (landing impedance where
// the leg is), then Recover and Stance; every abort a true one (the simulator's foot off
// the ground or its force below the threshold in the window), jump 1 (from the plan's own
// stance) not aborted, no fall. After an abort the foot lies where the aborted hop put
// it: near the plan's stance the next thrust completes; elsewhere it aborts again, and
// the thrust.max_consecutive_aborts-th in a row latches Fault(stance_lost), damped.
// Which one follows depends on the table (for some start poses the Fault, for the
// shipped tables a later thrust completes), so both are checked as they come (the test
// prints which).
TEST(ExecutiveSim, AFootOffTheGroundInTheThrustAbortsIntoBrakingAndRecovers) {
  ExecutiveConfig cfg = load_executive_config(SPRINGBOK_CONFIG_DIR "/executive.yaml");
  cfg.foot_placement.tolerance_m = 1.0;
  const sim::CyclicResult r = baseline_cycles(cfg, 2);
  EXPECT_FALSE(r.fell) << r.termination;
  EXPECT_TRUE(r.simulator_failure.empty()) << r.simulator_failure;
  EXPECT_GE(r.thrust_aborts, 1);
  EXPECT_EQ(r.false_thrust_aborts, 0);
  if (r.faults.empty()) {
    // A thrust after the abort completed: the run's two jumps.
    EXPECT_EQ(r.jumps_completed, 2u);
    EXPECT_LT(r.thrust_aborts, cfg.thrust.max_consecutive_aborts);
  } else {
    // The aborts into Braking, then the one that latches the Fault from Thrust.
    EXPECT_EQ(r.thrust_aborts, cfg.thrust.max_consecutive_aborts - 1);
    ASSERT_EQ(r.faults.size(), 1u);
    EXPECT_NE(r.faults.front().find("stance_lost in thrust"), std::string::npos) << r.faults.front();
    EXPECT_TRUE(r.fault_latched_and_damped);
    EXPECT_EQ(r.ticks.back().phase, Phase::kFault);
  }
  ASSERT_GE(r.jumps.size(), 2u);
  EXPECT_FALSE(r.jumps[0].aborted);
  EXPECT_TRUE(r.jumps[0].completed);
  EXPECT_TRUE(r.jumps[1].aborted);
  // After the abort: Braking, Recover, Stance, and the next thrust (counted by jump_index).
  bool recovered_after_abort = false;
  std::uint32_t aborts_seen = 0;
  for (std::size_t k = 1; k < r.ticks.size(); ++k) {
    if (r.ticks[k].thrust_aborts > aborts_seen) aborts_seen = r.ticks[k].thrust_aborts;
    if (aborts_seen > 0 && r.ticks[k - 1].phase == Phase::kRecover && r.ticks[k].phase == Phase::kStance)
      recovered_after_abort = true;
  }
  EXPECT_TRUE(recovered_after_abort);
  EXPECT_EQ(r.ticks.back().jump_index, static_cast<std::uint32_t>(r.jumps.size()));
  std::printf("baseline landing, stance check armed from the start: %d aborts (%d false), %u jumps completed, %s\n",
              r.thrust_aborts, r.false_thrust_aborts, r.jumps_completed,
              r.faults.empty() ? "no fault" : r.faults.front().c_str());
}

// The abort counter's latch, whatever the table: with max_consecutive_aborts 1 the first
// abort goes from Thrust to Fault(stance_lost), damped, and the leg does not fall. As
// above, the foot left by the baseline landing is not hopped first (tolerance 1 m), so the
// second thrust's start blend lifts it with the check armed.
TEST(ExecutiveSim, TheConsecutiveAbortLimitLatchesStanceLostFromThrust) {
  ExecutiveConfig cfg = load_executive_config(SPRINGBOK_CONFIG_DIR "/executive.yaml");
  cfg.foot_placement.tolerance_m = 1.0;
  cfg.thrust.max_consecutive_aborts = 1;
  const sim::CyclicResult r = baseline_cycles(cfg, 2);
  EXPECT_FALSE(r.fell) << r.termination;
  EXPECT_EQ(r.jumps_completed, 1u);
  EXPECT_EQ(r.thrust_aborts, 0);  // the latching abort goes to Fault, not Braking
  ASSERT_EQ(r.faults.size(), 1u);
  EXPECT_NE(r.faults.front().find("stance_lost in thrust"), std::string::npos) << r.faults.front();
  EXPECT_TRUE(r.fault_latched_and_damped);
  EXPECT_EQ(r.ticks.back().phase, Phase::kFault);
}

// The baseline landing (issue 6's fixed q [0.6, 0.6]) leaves the foot at tip x -0.17 m
// from the hip, the compiled table's stance holds it at 0.0 m: Recover hops it across
// (foot_placement.hop_blend_s under the thrust's gains) and every thrust starts from the
// plan's foot, so its stance check is armed from the start and no thrust aborts.
TEST(ExecutiveSim, RecoverHopsTheBaselineLandingsFootToThePlansStance) {
  const trajectories::ThrustTable* table = trajectories::find_thrust_table("max_height");
  ASSERT_NE(table, nullptr);
  const ExecutiveConfig cfg = load_executive_config(SPRINGBOK_CONFIG_DIR "/executive.yaml");
  const sim::CyclicResult r = baseline_cycles(cfg, 3);
  EXPECT_FALSE(r.fell) << r.termination;
  EXPECT_TRUE(r.faults.empty()) << r.faults.front();
  EXPECT_EQ(r.jumps_completed, 3u);
  EXPECT_EQ(r.thrust_aborts, 0);
  const model::Model m = model::Model::from_config(leg());
  const double plan_tip_x = trajectories::tip_x_from_hip_m(m, table->samples[0].q_rad);
  // The true foot (the simulator's joints) at every thrust's first tick, and the hops:
  // lift-offs of the simulated foot while the executive is in Recover.
  int thrusts = 0;
  std::size_t row = 0;
  for (std::size_t k = 1; k < r.ticks.size(); ++k) {
    while (row + 1 < r.run.log.size() && r.run.log[row + 1].time_s <= r.ticks[k].time_s) ++row;
    if (r.ticks[k - 1].phase != Phase::kThrust && r.ticks[k].phase == Phase::kThrust) {
      ++thrusts;
      const sim::LogRow& at = r.run.log[row];
      const double q[2] = {at.q[1], at.q[2]};
      EXPECT_NEAR(trajectories::tip_x_from_hip_m(m, q), plan_tip_x, cfg.foot_placement.tolerance_m)
          << "thrust " << thrusts << " at t = " << r.ticks[k].time_s << " s";
    }
  }
  EXPECT_EQ(thrusts, 3);
  // One hop after each landing (the run ends back in Stance), each placing the foot in
  // time: none timed out.
  EXPECT_EQ(r.foot_hops, r.jumps_completed);
  EXPECT_EQ(r.foot_placement_timeouts, 0u);
}

}  // namespace
}  // namespace springbok::fsm
