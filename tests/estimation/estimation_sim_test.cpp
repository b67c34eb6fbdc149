// The estimators against the simulator's truth, with its sensor noise on
// (config/sim.yaml: 0.05 A current, 0.002 rad/s velocity noise, 14-bit encoders):
// the executive runs cyclic jumps and every tick is compared with the simulated leg.
// The jumps come from a thrust table recorded from the simulator (and from every
// compiled thrust table, once there are any).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "executive_sim.hpp"
#include "springbok/sim/sim_config.hpp"

namespace springbok::estimation {
namespace {

using fsm::Phase;

const model::LegConfig& leg() {
  static const model::LegConfig c = model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");
  return c;
}
const sim::SimConfig& sim_config() {
  static const sim::SimConfig c = sim::load_sim_config(SPRINGBOK_CONFIG_DIR "/sim.yaml");
  return c;
}

struct JumpStats {
  double touchdown_delay_ms = 0, liftoff_delay_ms = 0;
  double landing_regen_j = 0, landing_regen_truth_j = 0;
  double apex_time_error_ms = 0, apex_height_error_m = 0;
};

struct Analysis {
  std::vector<JumpStats> jumps;
  int false_touchdowns = 0, false_liftoffs = 0;          // the executive's (gated) edges
  int raw_false_touchdowns = 0, raw_false_liftoffs = 0;  // the ungated Schmitt trigger
  double max_stance_base_error_m = 0, max_flight_base_error_m = 0;
  double regen_j = 0, regen_truth_j = 0;
  fsm::FaultCode fault = fsm::FaultCode::kNone;
  unsigned jumps_completed = 0;
};

Analysis run_and_compare(const trajectories::ThrustTable& table, fsm::LandingMode mode, double duration_s,
                         bool start_at_table_pose, const model::LegConfig& sim_leg = leg(),
                         const sim::SimConfig& sc = sim_config()) {
  // The executive knows the nominal leg; the simulated one may differ.
  sim::LegSimulator simulator(sim_leg, sc);
  const model::Model& m = simulator.model();
  fsm::ExecutiveConfig cfg = fsm::load_executive_config(SPRINGBOK_CONFIG_DIR "/executive.yaml");
  cfg.stance.mode = fsm::StanceMode::kCyclic;
  // The recorded push is paired with no landing table; the compiled tables are checked.
  const bool compiled = trajectories::find_thrust_table(table.name) == &table;
  fsm::Executive ex(model::Model::from_config(leg()), cfg, table, trajectories::landing_table(), mode,
                    compiled ? fsm::PlacementCheck::kRequired : fsm::PlacementCheck::kWaived);
  testing::ExecutiveController ctl(ex);
  std::vector<ContactEdge> raw;
  ctl.around_step = [&](bool entering) {
    if (!entering) raw.push_back(ex.detector().raw_edge());
  };
  sim::RunOptions opt;
  opt.stop_when_settled = false;
  const sim::RunResult r = simulator.run(start_at_table_pose ? testing::table_start_state(m, table)
                                                           : testing::standing_state(m, {-0.6, -1.2}),
                                        ctl, duration_s, opt);

  if (std::getenv("SPRINGBOK_DEBUG")) {
    for (const sim::Event& e : r.events)
      std::printf("event %s %.9f %s -> %s\n", sim::to_string(e.kind), e.time_s, sim::to_string(e.phase_before),
                  sim::to_string(e.phase_after));
    for (std::size_t i = 1; i < ctl.outputs.size(); ++i)
      if (ctl.outputs[i].phase != ctl.outputs[i - 1].phase)
        std::printf("%.4f -> %s (%s) F %.1f\n", ctl.inputs[i].time_s, fsm::to_string(ctl.outputs[i].phase),
                    fsm::to_string(ctl.outputs[i].fault), ctl.outputs[i].normal_force_n);
  }
  std::vector<const sim::LogRow*> ticks;
  for (const sim::LogRow& row : r.log)
    if (row.event < 0 && (ticks.empty() || row.time_s > ticks.back()->time_s)) ticks.push_back(&row);
  if (std::getenv("SPRINGBOK_DEBUG")) {
    double m0 = 0, t0 = 0;
    for (std::size_t i = 1; i < std::min(ticks.size(), ctl.outputs.size()); ++i)
      if (ctl.outputs[i].phase != ctl.outputs[i - 1].phase) {
        std::printf("  %-10s metered %8.3f J true %8.3f J\n", fsm::to_string(ctl.outputs[i - 1].phase),
                    ctl.outputs[i].regen_energy_j - m0, ticks[i]->energy.regen_j - t0);
        m0 = ctl.outputs[i].regen_energy_j;
        t0 = ticks[i]->energy.regen_j;
      }
  }
  const std::size_t n = std::min(ticks.size(), ctl.outputs.size());
  // The truth's flights: airborne intervals longer than 0.15 s. The tip may also hop
  // for a few ms (up to ~75 ms seen) when a plan runs at f_z = 0 in its
  // counter-movement; those are not the jump's flight.
  struct Interval {
    double liftoff_s, touchdown_s;
  };
  std::vector<Interval> flights;
  {
    double lo = -1;
    for (const sim::Event& e : r.events) {
      if (e.kind == sim::EventKind::kLiftoff && lo < 0) lo = e.time_s;
      if (e.kind == sim::EventKind::kTouchdown && lo >= 0) {
        if (e.time_s - lo > 0.15) flights.push_back({lo, e.time_s});
        lo = -1;
      }
    }
  }
  Analysis a;
  a.fault = ctl.outputs.back().fault;
  a.jumps_completed = ctl.outputs.back().jumps_completed;
  a.regen_j = ctl.outputs.back().regen_energy_j;
  a.regen_truth_j = r.energy.regen_j;
  auto airborne = [&](double t) {  // in any airborne interval, hops included
    bool air = false;
    for (const sim::Event& e : r.events) {
      if (e.time_s > t) break;
      if (e.kind == sim::EventKind::kLiftoff) air = true;
      if (e.kind == sim::EventKind::kTouchdown) air = false;
    }
    return air;
  };
  auto in_flight = [&](double t, const Interval** which) {  // in one of the jump's flights
    for (const Interval& f : flights)
      if (t > f.liftoff_s && t <= f.touchdown_s) {
        if (which) *which = &f;
        return true;
      }
    return false;
  };
  model::Kinematics k;
  const Interval* current = nullptr;  // the flight whose touchdown is awaited
  double apex_time = -1, apex_height = -1e9;
  std::size_t landing_start_tick = 0;  // the tick that entered Touchdown; 0 outside a landing
  for (std::size_t i = 1; i < n; ++i) {
    const double t = ticks[i]->time_s;
    const fsm::Outputs& o = ctl.outputs[i];
    const Phase before = ctl.outputs[i - 1].phase;
    const bool air = airborne(t);
    // Gated edges against the truth. A lift-off is the detector's claim that the
    // ground force fell below the release threshold (50 N): it is false if the true
    // force is above that, or if no jump's flight starts within 20 ms (an extended leg
    // may slide on a few N for ~7 ms before it leaves). A touchdown cannot be seen
    // before the impact, and is false unless a flight ended 0-5 ms before it.
    const Interval* f = nullptr;
    const bool flying = in_flight(t, &f);
    if (o.phase == Phase::kFlight && before == Phase::kThrust) {
      const Interval* near = nullptr;
      for (const Interval& fl : flights)
        if (t - fl.liftoff_s >= -0.02 && t - fl.liftoff_s <= 0.005) near = &fl;
      const double f_true = air ? 0.0 : ticks[i]->contact_force_n.y();
      if (!near || f_true > cfg.estimation.contact.release_n) {
        ++a.false_liftoffs;
      } else {
        a.jumps.push_back(JumpStats{});
        a.jumps.back().liftoff_delay_ms = 1e3 * (t - near->liftoff_s);
        current = near;
      }
    }
    if (o.phase == Phase::kTouchdown) {
      if (!current || t < current->touchdown_s || t - current->touchdown_s > 0.005) {
        ++a.false_touchdowns;
      } else {
        JumpStats& js = a.jumps.back();
        js.touchdown_delay_ms = 1e3 * (t - current->touchdown_s);
        js.apex_time_error_ms = 1e3 * (o.predicted_apex_time_s - apex_time);
        js.apex_height_error_m = o.predicted_apex_com_height_m - apex_height;
        current = nullptr;
        apex_height = -1e9;
      }
    }
    // The raw trigger: a touchdown while airborne, a lift-off in Thrust before the real one.
    if (raw[i] == ContactEdge::kTouchdown && flying) ++a.raw_false_touchdowns;
    if (raw[i] == ContactEdge::kLiftoff && o.phase == Phase::kThrust && !air) ++a.raw_false_liftoffs;
    // Base height: kinematics in stance, ballistic in flight.
    const double err = std::abs(o.base_height_m - ticks[i]->q[0]);
    if (flying && o.phase == Phase::kFlight) a.max_flight_base_error_m = std::max(a.max_flight_base_error_m, err);
    if (!air && (o.phase == Phase::kStance || o.phase == Phase::kThrust || o.phase == Phase::kBraking))
      a.max_stance_base_error_m = std::max(a.max_stance_base_error_m, err);
    if (flying) {
      model::forward_kinematics<double>(m, ticks[i]->q, ticks[i]->v, k);
      if (k.com.y() > apex_height) {
        apex_height = k.com.y();
        apex_time = t;
      }
    }
    // Landing energy, metered and true, from Touchdown to the end of Braking. A braking
    // that a stance-check abort began (Thrust -> Braking) is no landing: the executive
    // restarts its landing count there, and the truth must not reach back to the last
    // touchdown's tick.
    if (o.phase == Phase::kTouchdown && before != Phase::kTouchdown) landing_start_tick = i;
    if (o.phase == Phase::kBraking && before == Phase::kThrust) landing_start_tick = 0;
    if (o.phase == Phase::kRecover && before == Phase::kBraking && landing_start_tick > 0 && !a.jumps.empty()) {
      a.jumps.back().landing_regen_j = o.landing_regen_energy_j;
      a.jumps.back().landing_regen_truth_j = ticks[i]->energy.regen_j - ticks[landing_start_tick]->energy.regen_j;
      landing_start_tick = 0;
    }
  }
  return a;
}

// `machine_must_complete`: the run itself must be clean (no fault, every jump done).
// Off for the compiled tables, whose replay in the simulator is the take-off work's
// business (docs/executive.md): there the estimators are judged on the jumps that happen.
void check(const Analysis& a, int expected_jumps, const std::string& what, bool machine_must_complete = true) {
  SCOPED_TRACE(what);
  if (machine_must_complete) {
    EXPECT_EQ(a.fault, fsm::FaultCode::kNone) << fsm::to_string(a.fault);
    EXPECT_EQ(a.jumps_completed, static_cast<unsigned>(expected_jumps));
    ASSERT_EQ(a.jumps.size(), static_cast<std::size_t>(expected_jumps));
  } else {
    std::printf("[ %s ] %zu flights, %u jumps completed, fault %s\n", what.c_str(), a.jumps.size(), a.jumps_completed,
                fsm::to_string(a.fault));
    ASSERT_GE(a.jumps.size(), 1u);
  }
  // The bound: touchdown seen within 5 ms (five ticks) of the true event.
  for (const JumpStats& j : a.jumps) {
    EXPECT_GE(j.touchdown_delay_ms, 0.0);
    EXPECT_LE(j.touchdown_delay_ms, 5.0);
    EXPECT_LE(j.liftoff_delay_ms, 5.0);  // and no earlier than 20 ms (else counted false)
    // The ballistic apex from the lift-off state. Its velocity misses what the ground
    // still gives after an early release: up to 50 N for up to 5 ms on ~11 kg, 0.023 m/s,
    // i.e. 2.3 ms of apex time and v dv / g = 7.7 mm of apex height at 3.3 m/s.
    EXPECT_LE(std::abs(j.apex_time_error_ms), 2.5);
    EXPECT_LE(std::abs(j.apex_height_error_m), 0.008);
    if (j.landing_regen_truth_j > 1.0) {
      EXPECT_NEAR(j.landing_regen_j, j.landing_regen_truth_j, 0.05 * j.landing_regen_truth_j);
    }
    std::printf("[ %s ] touchdown delay %.2f ms, lift-off delay %.2f ms, apex error %.2f ms %.2f mm, landing regen %.3f J (truth %.3f J)\n",
                what.c_str(), j.touchdown_delay_ms, j.liftoff_delay_ms, j.apex_time_error_ms,
                1e3 * j.apex_height_error_m, j.landing_regen_j, j.landing_regen_truth_j);
  }
  EXPECT_EQ(a.false_touchdowns, 0);
  EXPECT_EQ(a.false_liftoffs, 0);
  // Stance kinematics: encoder quantisation 7.7e-6 rad on a 0.75 m leg: ~10 um.
  EXPECT_LT(a.max_stance_base_error_m, 1e-4);
  // Flight: that 0.023 m/s over a flight of up to 0.7 s.
  EXPECT_LT(a.max_flight_base_error_m, 0.016);
  // The bound on the energy meter.
  EXPECT_NEAR(a.regen_j, a.regen_truth_j, 0.05 * a.regen_truth_j);
  std::printf("[ %s ] false detections: %d touchdown, %d lift-off (raw trigger: %d, %d); base error stance %.1f um, "
              "flight %.2f mm; regen %.3f J metered, %.3f J true (%+.2f %%)\n",
              what.c_str(), a.false_touchdowns, a.false_liftoffs, a.raw_false_touchdowns, a.raw_false_liftoffs,
              1e6 * a.max_stance_base_error_m, 1e3 * a.max_flight_base_error_m, a.regen_j, a.regen_truth_j,
              100.0 * (a.regen_j / a.regen_truth_j - 1.0));
}

TEST(EstimationSim, RecordedPushJumpsWithNoise) {
  const auto table = testing::record_push_table(leg(), sim_config());
  ASSERT_GT(table->table.num_samples, 0);
  // A table within what a plan may use (0.95 of the 20 rad/s limit).
  ASSERT_LT(table->max_speed_rad_per_s, 0.95 * leg().joints[1].velocity_limit_rad_per_s);
  // Settle 1.8 s and its foot hop (the push's stance is not the start pose's), then a
  // cycle of ~3 s with Recover's hop: three jumps in 11 s (a fourth is not done by then).
  check(run_and_compare(table->table, fsm::LandingMode::kOptimized, 11.0, false), 3, "push table, optimized landing");
  check(run_and_compare(table->table, fsm::LandingMode::kBaseline, 11.0, false), 3, "push table, baseline landing");
}

// The campaign's worst corners (issue 7): masses +-10 %, joint friction +-30 %, sensor
// noise doubled; the executive keeps the nominal model. Model errors enter the observer
// as a force offset: 10 % of the 12 kg leg is 12 N in stance, friction +-30 % of the
// knee's 10.7 Nm static friction is ~3 Nm, ~10 N at the tip: well inside the 10 N
// hysteresis band plus the 50 N margin to zero.
TEST(EstimationSim, RobustToTheCampaignsModelErrors) {
  const auto table = testing::record_push_table(leg(), sim_config());
  ASSERT_GT(table->table.num_samples, 0);
  sim::SimConfig noisy = sim_config();
  noisy.sensors.current_noise_std_a *= 2;
  noisy.sensors.velocity_noise_std_rad_per_s *= 2;
  // The two opposite corners (all four pass; two keep the test short).
  for (const auto& [mass, friction] : {std::pair{0.9, 0.7}, std::pair{1.1, 1.3}}) {
      model::LegConfig off = leg();
      for (model::BodyConfig* b : {&off.base, &off.femur, &off.shin}) b->mass_kg *= mass;
      for (model::ActuatorConfig& a : off.actuators) {
        a.static_friction_nm *= friction;
        a.viscous_friction_nm_s_per_rad *= friction;
      }
      char what[96];
      std::snprintf(what, sizeof what, "push table, masses x%.1f, friction x%.1f, noise x2", mass, friction);
      check(run_and_compare(table->table, fsm::LandingMode::kOptimized, 7.3, false, off, noisy), 2, what);
    }
}

TEST(EstimationSim, CompiledThrustTablesWithNoise) {
  if (trajectories::thrust_tables().empty()) GTEST_SKIP() << "no compiled thrust table yet";
  // Every table with the landing table it is paired with (the foot placed where its
  // thrust starts), and with the baseline landing (issue 6's fixed comparison), which
  // leaves the foot at tip x -0.17 m: Recover hops it to the plan's stance (the foot
  // placement), and should that time out the next thrust re-places it in a hop that the
  // stance check waits out (stance_check_replaced_from_s). A table whose whole stance is
  // shorter (apex_0p10: 69 ms) would lift off in that hop itself, so the executive refuses
  // it with the baseline landing at Start, before anything moves (docs/executive.md).
  const fsm::ExecutiveConfig cfg = fsm::load_executive_config(SPRINGBOK_CONFIG_DIR "/executive.yaml");
  const double replaced_by_s = fsm::stance_needed_to_replace_foot_s(cfg);
  for (const trajectories::ThrustTable* t : trajectories::thrust_tables()) {
    check(run_and_compare(*t, fsm::LandingMode::kOptimized, 7.5, true), 2, std::string(t->name) + ", optimized landing", false);
    const Analysis baseline = run_and_compare(*t, fsm::LandingMode::kBaseline, 7.5, true);
    if (t->stance_samples * t->dt_s >= replaced_by_s) {
      check(baseline, 2, std::string(t->name) + ", baseline landing", false);
    } else {
      EXPECT_EQ(baseline.fault, fsm::FaultCode::kStancePlacementRefused) << t->name;
      EXPECT_EQ(baseline.jumps_completed, 0u) << t->name;
      EXPECT_TRUE(baseline.jumps.empty()) << t->name;
    }
  }
  // The table the cyclic comparison plays with both landings must be among them.
  const trajectories::ThrustTable* compared = trajectories::find_thrust_table("max_height");
  ASSERT_NE(compared, nullptr);
  EXPECT_GE(compared->stance_samples * compared->dt_s, replaced_by_s);
}

}  // namespace
}  // namespace springbok::estimation
