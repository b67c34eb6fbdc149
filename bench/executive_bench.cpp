// The executive's tick over a recorded jump: per-tick time (median, 99.9th percentile,
// max) and the allocations inside step(). The inputs are recorded once from the
// simulator (sensor noise on: settle, thrust, flight, touchdown, braking, recover) on
// the max_height thrust table (else the first compiled one), or on a push table
// recorded from the simulator when none is compiled; the benchmark then replays them
// into the executive, tick by tick.
// Targets (issue 7): median <= 5 us, p99.9 <= 20 us, 0 allocations. median/p99/p99.9/
// max are over every tick of every replay (wall time, preemptions included);
// tick_cost_* over the per-tick medians across replays (the code's own cost).
#include <algorithm>
#include <chrono>
#include <vector>

#include <benchmark/benchmark.h>

#include "counting_allocator.hpp"
#include "executive_sim.hpp"
#include "springbok/sim/sim_config.hpp"

namespace {

using namespace springbok;

struct Recording {
  model::LegConfig leg = model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");
  fsm::ExecutiveConfig config = fsm::load_executive_config(SPRINGBOK_CONFIG_DIR "/executive.yaml");
  std::unique_ptr<testing::RecordedTable> push;
  const trajectories::ThrustTable* table = nullptr;
  std::vector<fsm::Inputs> inputs;
  Recording() {
    const sim::SimConfig sc = sim::load_sim_config(SPRINGBOK_CONFIG_DIR "/sim.yaml");
    config.stance.mode = fsm::StanceMode::kCyclic;
    if (!trajectories::thrust_tables().empty()) {
      // The cyclic test's jump (max_height), else the first compiled one.
      table = trajectories::find_thrust_table("max_height");
      if (!table) table = trajectories::thrust_tables()[0];
    } else {
      push = testing::record_push_table(leg, sc);
      table = &push->table;
    }
    sim::LegSimulator simulator(leg, sc);
    // The recorded push is paired with no landing table: its placement is not checked.
    fsm::Executive ex(simulator.model(), config, *table, trajectories::landing_table(), fsm::LandingMode::kOptimized,
                      push ? fsm::PlacementCheck::kWaived : fsm::PlacementCheck::kRequired);
    testing::ExecutiveController ctl(ex);
    sim::RunOptions opt;
    opt.stop_when_settled = false;
    opt.record_log = false;
    simulator.run(testing::table_start_state(simulator.model(), *table), ctl, 4.5, opt);  // one jump
    inputs = ctl.inputs;
  }
};

const Recording& recording() {
  static const Recording r;
  return r;
}

void BM_ExecutiveTick(benchmark::State& state) {
  const Recording& rec = recording();
  fsm::Executive ex(model::Model::from_config(rec.leg), rec.config, *rec.table, trajectories::landing_table(),
                    fsm::LandingMode::kOptimized);
  std::vector<double> tick_ns;
  tick_ns.reserve(rec.inputs.size() * 64);
  // Per tick index, its times over the replays: the median of those is the code's own
  // cost of that tick, free of the preemptions of a shared machine.
  std::vector<std::vector<double>> by_tick(rec.inputs.size());
  for (auto& v : by_tick) v.reserve(64);
  long jumps = 0;
  for (auto _ : state) {
    ex.reset();
    double total_s = 0;
    for (std::size_t k = 0; k < rec.inputs.size(); ++k) {
      const fsm::Inputs& in = rec.inputs[k];
      springbok::testing::count_allocations(true);
      const auto t0 = std::chrono::steady_clock::now();
      const fsm::Outputs& o = ex.step(in);
      const auto t1 = std::chrono::steady_clock::now();
      springbok::testing::count_allocations(false);
      benchmark::DoNotOptimize(&o);
      const double ns = std::chrono::duration<double, std::nano>(t1 - t0).count();
      total_s += 1e-9 * ns;
      if (tick_ns.size() < tick_ns.capacity()) tick_ns.push_back(ns);
      if (by_tick[k].size() < by_tick[k].capacity()) by_tick[k].push_back(ns);
    }
    jumps += ex.outputs().jumps_completed;
    state.SetIterationTime(total_s);
  }
  std::sort(tick_ns.begin(), tick_ns.end());
  auto pct = [&](double p) { return tick_ns[std::min(tick_ns.size() - 1, static_cast<std::size_t>(p * tick_ns.size()))]; };
  state.counters["ticks_per_jump"] = static_cast<double>(rec.inputs.size());
  state.counters["jumps_per_replay"] = static_cast<double>(jumps) / static_cast<double>(state.iterations());
  state.counters["median_us"] = 1e-3 * pct(0.5);
  state.counters["p99_us"] = 1e-3 * pct(0.99);
  state.counters["p99.9_us"] = 1e-3 * pct(0.999);
  state.counters["max_us"] = 1e-3 * tick_ns.back();
  std::vector<double> medians;
  for (auto& v : by_tick) {
    std::sort(v.begin(), v.end());
    medians.push_back(v[v.size() / 2]);
  }
  std::sort(medians.begin(), medians.end());
  state.counters["tick_cost_p99.9_us"] = 1e-3 * medians[static_cast<std::size_t>(0.999 * medians.size())];
  state.counters["tick_cost_max_us"] = 1e-3 * medians.back();
  state.counters["allocations"] = static_cast<double>(springbok::testing::allocations());
  state.SetLabel(rec.table->name);
}
BENCHMARK(BM_ExecutiveTick)->UseManualTime()->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
