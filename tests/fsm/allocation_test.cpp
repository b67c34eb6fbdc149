// No allocation in the tick: a counting global operator new, switched on only inside
// Executive::step, over a full simulated jump (settle, thrust, flight, touchdown,
// braking, recover) with missed replies.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "executive_sim.hpp"
#include "springbok/sim/sim_config.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

// The replacements pair malloc with free; GCC cannot see that they replace the
// global pair and warns about free() on new's pointer.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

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
  Executive ex(simulator.model(), config, table->table, trajectories::landing_table(), LandingMode::kOptimized);
  testing::ExecutiveController ctl(ex);
  ctl.inputs.reserve(6000);
  ctl.outputs.reserve(6000);
  ctl.output_bytes.reserve(6000);
  ctl.drop_reply = [](long k, int j) { return k % 100 == 50 && j == 0; };
  long ticks = 0;
  ctl.around_step = [&](bool entering) {
    g_counting.store(entering, std::memory_order_relaxed);
    ticks += entering;
  };
  // The counter itself is live: an allocation while counting is seen.
  // (operator new called directly: a new-expression may be elided by the compiler.)
  g_counting = true;
  ::operator delete(::operator new(16));
  g_counting = false;
  ASSERT_EQ(g_allocations.load(), 1);
  g_allocations = 0;

  sim::RunOptions opt;
  opt.stop_when_settled = false;
  opt.record_log = false;
  simulator.run(testing::standing_state(simulator.model(), {-0.6, -1.2}), ctl, 5.0, opt);
  EXPECT_GT(ticks, 4900);
  EXPECT_EQ(ctl.outputs.back().jumps_completed, 1u) << to_string(ctl.outputs.back().fault);
  EXPECT_EQ(g_allocations.load(), 0) << "allocations inside Executive::step";
}

}  // namespace
}  // namespace springbok::fsm
