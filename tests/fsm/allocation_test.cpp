// No allocation in the tick: the counting allocator of tests/support, switched on only inside
// Executive::step, over a full simulated jump (settle, thrust, flight, touchdown,
// braking, recover and its foot hop, stance again) with missed replies.
#include <gtest/gtest.h>

#include "counting_allocator.hpp"
#include "executive_sim.hpp"
#include "springbok/sim/sim_config.hpp"

namespace springbok::fsm {
namespace {

TEST(ExecutiveAllocation, NoTickAllocatesOverAFullJump) {
  const model::LegConfig leg = model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");
  const sim::SimConfig sc = sim::load_sim_config(SPRINGBOK_CONFIG_DIR "/sim.yaml");
  const auto table = testing::record_push_table(leg, sc);
  ASSERT_GT(table->table.num_samples, 0);
  ExecutiveConfig config = load_executive_config(SPRINGBOK_CONFIG_DIR "/executive.yaml");
  config.stance.mode = StanceMode::kCyclic;
  sim::LegSimulator simulator(leg, sc);
  Executive ex(simulator.model(), config, table->table, trajectories::landing_table(), LandingMode::kOptimized,
               PlacementCheck::kWaived);  // a recorded push, paired with no landing table
  testing::ExecutiveController ctl(ex);
  ctl.inputs.reserve(8000);
  ctl.outputs.reserve(8000);
  ctl.output_bytes.reserve(8000);
  ctl.drop_reply = [](long k, int j) { return k % 100 == 50 && j == 0; };
  long ticks = 0;
  ctl.around_step = [&](bool entering) {
    springbok::testing::count_allocations(entering);
    ticks += entering;
  };
  // The counter itself is live: an allocation while counting is seen.
  // (operator new called directly: a new-expression may be elided by the compiler.)
  springbok::testing::count_allocations(true);
  ::operator delete(::operator new(16));
  springbok::testing::count_allocations(false);
  ASSERT_EQ(springbok::testing::allocations(), 1);
  springbok::testing::reset_allocations();

  sim::RunOptions opt;
  opt.stop_when_settled = false;
  opt.record_log = false;
  simulator.run(testing::standing_state(simulator.model(), {-0.6, -1.2}), ctl, 7.0, opt);
  EXPECT_GT(ticks, 6900);
  EXPECT_GE(ctl.outputs.back().jumps_completed, 1u) << to_string(ctl.outputs.back().fault);
  EXPECT_EQ(ctl.outputs.back().fault, FaultCode::kNone) << to_string(ctl.outputs.back().fault);
  // The counted ticks include a foot hop in Recover and the way on to Stance after it (the
  // recorded push's stance is not the landing's).
  bool hop_in_recover = false, stance_after_recover = false;
  for (std::size_t k = 1; k < ctl.outputs.size(); ++k) {
    const Outputs& o = ctl.outputs[k];
    hop_in_recover |= o.phase == Phase::kRecover && o.joints[0].kp_nm_per_rad == config.thrust.gains.kp_nm_per_rad[0];
    stance_after_recover |= hop_in_recover && ctl.outputs[k - 1].phase == Phase::kRecover && o.phase == Phase::kStance;
  }
  EXPECT_TRUE(hop_in_recover);
  EXPECT_TRUE(stance_after_recover);
  EXPECT_EQ(springbok::testing::allocations(), 0) << "allocations inside Executive::step";
}

}  // namespace
}  // namespace springbok::fsm
