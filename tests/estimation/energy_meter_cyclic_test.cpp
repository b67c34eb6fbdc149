// The executive's energy meter against the simulator's battery ledger on the cyclic
// jump test (leg_sim cyclic: the compiled max_height table, the shipped landing table
// and the baseline landing, sensor noise on), like with like: the meter's landing
// energy spans the executive's landing window, from the tick it DETECTS the touchdown
// to the tick it leaves Braking, so the ledger is read over those same ticks.
//
// Why that matters (measured, 3 jumps): the ledger from the TRUE touchdown
// also holds what the drives regenerate in the 0.2-0.8 ms before the detection, right
// after the impact when the joint speeds and the damping torque peak: 0.13-0.27 J of the
// baseline's 2.9-3.1 J per landing (4-9 %), 0.10-0.46 J of the optimised 31.4 J (0.3-1.5 %).
// That energy is real but outside the window the executive meters; over the same window
// the meter reads 0.7 % (baseline) and 0.35 % (optimised) low.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "springbok/fsm/executive_config.hpp"
#include "springbok/model/leg_config.hpp"
#include "springbok/sim/cyclic.hpp"
#include "springbok/sim/sim_config.hpp"
#include "springbok/trajectories/landing_table.hpp"
#include "springbok/trajectories/thrust_table.hpp"

namespace springbok::estimation {
namespace {

// The ledger's regenerated energy at a tick time (its tick rows; events between them are
// their own rows at other times).
double ledger_at(const sim::RunResult& r, double time_s) {
  double regen = 0;
  for (const sim::LogRow& w : r.log) {
    if (w.time_s > time_s + 1e-9) break;
    if (w.event < 0) regen = w.energy.regen_j;
  }
  return regen;
}

void check_meter(fsm::LandingMode mode, const char* what) {
  SCOPED_TRACE(what);
  const model::LegConfig leg = model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");
  const sim::SimConfig sc = sim::load_sim_config(SPRINGBOK_CONFIG_DIR "/sim.yaml");
  const fsm::ExecutiveConfig ecfg = fsm::load_executive_config(SPRINGBOK_CONFIG_DIR "/executive.yaml");
  const trajectories::ThrustTable* table = trajectories::find_thrust_table("max_height");
  ASSERT_NE(table, nullptr);
  sim::CyclicSpec spec;
  spec.jumps = 3;  // a cycle is ~3.3 s; three landings keep the test to a few seconds
  spec.landing = mode;
  spec.keep_logs = true;
  const sim::CyclicResult r = sim::run_cyclic(leg, sc, leg, ecfg, *table, trajectories::landing_table(), spec);
  int landings = 0;
  double metered_j = 0, ledger_j = 0;
  for (const sim::JumpRecord& j : r.jumps) {
    if (j.touchdown_detected_s < 0 || j.braking_end_s < 0) continue;
    ++landings;
    const double same_window_j = ledger_at(r.run, j.braking_end_s) - ledger_at(r.run, j.touchdown_detected_s);
    // From the last tick at or before the true touchdown (the leg is in flight until then).
    const double before_detection_j = ledger_at(r.run, j.touchdown_detected_s) - ledger_at(r.run, j.touchdown_true_s);
    std::printf("[ %s ] landing %d: metered %.4f J, ledger same window %.4f J (%+.2f %%); ledger from the true "
                "touchdown %.4f J, of which %.4f J in the %.2f ms before the detection\n",
                what, j.index, j.metered_landing_regen_j, same_window_j, 100.0 * (j.metered_landing_regen_j / same_window_j - 1.0),
                same_window_j + before_detection_j, before_detection_j, 1e3 * j.detection_delay_s);
    // The bound, per landing.
    EXPECT_NEAR(j.metered_landing_regen_j, same_window_j, 0.05 * same_window_j) << "landing " << j.index;
    metered_j += j.metered_landing_regen_j;
    ledger_j += same_window_j;
  }
  EXPECT_EQ(landings, spec.jumps);
  EXPECT_NEAR(metered_j, ledger_j, 0.05 * ledger_j);
}

TEST(EnergyMeterCyclic, AgreesWithTheBatteryLedgerOverTheLandingWindowOptimized) {
  check_meter(fsm::LandingMode::kOptimized, "optimized");
}
TEST(EnergyMeterCyclic, AgreesWithTheBatteryLedgerOverTheLandingWindowBaseline) {
  check_meter(fsm::LandingMode::kBaseline, "baseline");
}

}  // namespace
}  // namespace springbok::estimation
