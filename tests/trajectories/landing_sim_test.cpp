// The shipped landing table in the simulator (leg_sim's drop, CVODE, rigid contact
// resolved after every tick's command): every entry lands at its design impact velocity
// and at +-10 %, its regenerated energy matches the optimiser's prediction, and at the
// paper's 2.7 m/s it beats the baseline landing 4x and the best of a practitioner's
// 3 x 3 x 3 hand grid; the gains interpolated between entries land too. A drop takes
// ~10-50 ms to simulate, so all 79 run in about a second.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "springbok/model/config_hash.hpp"
#include "springbok/model/leg_config.hpp"
#include "springbok/sim/drop.hpp"
#include "springbok/sim/sim_config.hpp"
#include "springbok/trajectories/landing_table.hpp"

namespace springbok::trajectories {
namespace {

struct Drop {
  sim::RunResult run;
  sim::DropSummary summary;
};

class LandingInSim : public ::testing::Test {
 protected:
  LandingInSim()
      : leg_(model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml")),
        sim_(leg_, sim::load_sim_config(SPRINGBOK_CONFIG_DIR "/sim.yaml")) {}

  // Free fall from the height whose closed-form impact speed is v.
  Drop drop(const LandingGains& g, double impact_velocity_mps) {
    sim::DropSpec spec;
    spec.height_m = impact_velocity_mps * impact_velocity_mps / (2.0 * leg_.gravity_mps2);
    for (int j = 0; j < 2; ++j) {
      spec.q_landing_rad[j] = g.q_landing_rad[j];
      spec.kp_nm_per_rad[j] = g.kp_nm_per_rad[j];
      spec.kd_nm_s_per_rad[j] = g.kd_nm_s_per_rad[j];
    }
    Drop d{sim::run_drop(sim_, spec), {}};
    d.summary = sim::summarize_drop(sim_.model(), spec, d.run);
    return d;
  }

  // The successful landing, with what failed in the message.
  static std::string failure(const Drop& d) {
    const sim::DropSummary& s = d.summary;
    std::ostringstream why;
    if (d.run.termination == sim::Termination::kIntegratorFailure) why << " integrator failure;";
    if (s.touchdowns != 1) why << " " << s.touchdowns << " touchdowns;";
    if (s.sliding_at_impact) why << " slides at the impact;";
    if (s.end_stop_hits != 0) why << " end stop;";
    if (!s.settled) why << " not settled;";
    for (const sim::Event& e : d.run.events) {
      if (e.kind == sim::EventKind::kSlip || e.kind == sim::EventKind::kSlideReversal ||
          e.kind == sim::EventKind::kLiftoff || e.kind == sim::EventKind::kKneeGround ||
          e.kind == sim::EventKind::kHipGround)
        why << " " << sim::to_string(e.kind) << " at " << e.time_s << " s;";
    }
    return why.str();
  }

  model::LegConfig leg_;
  sim::LegSimulator sim_;
};

TEST_F(LandingInSim, EveryEntryLandsAtItsDesignVelocityAndTenPercentOff) {
  const LandingTable& t = landing_table();
  for (int i = 0; i < t.num_entries; ++i) {
    const LandingEntry& e = t.entries[i];
    for (double f : {0.9, 1.0, 1.1}) {
      const Drop d = drop(e.gains, f * e.impact_velocity_mps);
      EXPECT_EQ(failure(d), "") << "entry " << e.impact_velocity_mps << " m/s dropped at " << f << " x";
      if (f == 1.0) {
        // The optimiser integrates the same closed loop (same drive law, friction, rotor
        // inertia, sticking impact) by 5 ms RK4 steps; its transcription error is ~1e-6
        // relative (docs/landing.md), the simulator's CVODE tolerance 1e-8: the remaining
        // gap is the 1 kHz command hold (the simulator's impedance acts on the torque it
        // computed at the last tick, the optimiser's continuously), which costs at most a
        // few tenths of a percent at the braking's 2..10 Hz. 2 % separates that from a
        // model mismatch (the 15 % is its acceptance bound).
        EXPECT_NEAR(d.summary.regen_energy_j, e.predicted_regen_energy_j, 0.02 * e.predicted_regen_energy_j)
            << "entry " << e.impact_velocity_mps << " m/s";
      }
    }
  }
}

// What the executive lands with: the gains interpolated at the predicted impact velocity.
// Midway between entries (the farthest from both) the interpolated landing lands too.
// The foot placement holds through the impact and the braking: every entry, at its design
// velocity and +-10 %, touches down at the stance tip x the table was made for (landing.yaml's
// stance.tip_x_from_hip_m; the entries carry it to the solver's 1e-6 m) and the tip stays there to the end
// of the run. 1e-6 m is a thousandth of the pairing tolerance (kStancePlacementToleranceM);
// a slip would move it by millimetres, the rigid stance's own drift is ~1e-9 m (sim.yaml
// projects beyond that at every tick).
TEST_F(LandingInSim, TheFootStaysWhereEveryEntryTouchesDown) {
  const LandingTable& t = landing_table();
  const double stance_x =
      YAML::LoadFile(SPRINGBOK_CONFIG_DIR "/landing.yaml")["stance"]["tip_x_from_hip_m"].as<double>();
  auto tip_x = [this](const model::Vec3& q) {
    model::Kinematics k;
    model::forward_kinematics<double>(sim_.model(), q, model::Vec3::Zero(), k);
    return k.tip.x() - k.hip.x();
  };
  double worst_drift = 0;
  for (int i = 0; i < t.num_entries; ++i) {
    const LandingEntry& e = t.entries[i];
    for (double f : {0.9, 1.0, 1.1}) {
      const Drop d = drop(e.gains, f * e.impact_velocity_mps);
      const sim::Event* td = d.run.first(sim::EventKind::kTouchdown);
      ASSERT_NE(td, nullptr) << "entry " << e.impact_velocity_mps << " m/s at " << f << " x";
      const double x0 = tip_x(td->q);
      EXPECT_NEAR(x0, stance_x, 1e-6) << "entry " << e.impact_velocity_mps << " m/s at " << f << " x";
      double drift = std::abs(tip_x(d.run.final_state.q) - x0);
      for (const sim::LogRow& row : d.run.log)
        if (row.time_s >= td->time_s && row.phase != sim::Phase::kFlight) drift = std::max(drift, std::abs(tip_x(row.q) - x0));
      EXPECT_LE(drift, 1e-6) << "entry " << e.impact_velocity_mps << " m/s at " << f << " x";
      worst_drift = std::max(worst_drift, drift);
    }
  }
  std::printf("largest tip x drift after touchdown over %d drops: %.2e m\n", 3 * t.num_entries, worst_drift);
}

TEST_F(LandingInSim, InterpolatedGainsMidwayBetweenEntriesLand) {
  const LandingTable& t = landing_table();
  const std::uint64_t hash = model::leg_config_hash(leg_);
  for (int i = 0; i + 1 < t.num_entries; ++i) {
    const double v = 0.5 * (t.entries[i].impact_velocity_mps + t.entries[i + 1].impact_velocity_mps);
    LandingGains g{};
    ASSERT_EQ(lookup_landing(t, hash, v, g), LandingLookup::kOk);
    EXPECT_EQ(failure(drop(g, v)), "") << v << " m/s";
  }
}

TEST_F(LandingInSim, OptimizedBeatsTheBaselineFourTimesAndTheHandGridAt2p7) {
  const LandingTable& t = landing_table();
  const double v = 2.7;
  LandingGains opt{};
  ASSERT_EQ(lookup_landing(t, model::leg_config_hash(leg_), v, opt), LandingLookup::kOk);
  const Drop o = drop(opt, v), b = drop(t.baseline, v);
  EXPECT_EQ(failure(o), "");
  EXPECT_EQ(failure(b), "");
  // The must-reach: >= 4x the baseline's regenerated energy.
  EXPECT_GE(o.summary.regen_energy_j, 4.0 * b.summary.regen_energy_j)
      << o.summary.regen_energy_j << " J vs baseline " << b.summary.regen_energy_j << " J";
  // Within 15 % of the prediction (the bound); the prediction at 2.7 m/s is the
  // table's, linear between its 2.5 and 2.75 m/s entries as the gains are.
  int i = 0;
  while (t.entries[i + 1].impact_velocity_mps < v) ++i;
  const LandingEntry &lo = t.entries[i], &hi = t.entries[i + 1];
  const double w = (v - lo.impact_velocity_mps) / (hi.impact_velocity_mps - lo.impact_velocity_mps);
  const double predicted = (1 - w) * lo.predicted_regen_energy_j + w * hi.predicted_regen_energy_j;
  EXPECT_NEAR(o.summary.regen_energy_j, predicted, 0.15 * predicted);
  // A practitioner's grid, both joints alike: shin vertical to deep crouch, soft to stiff, light to heavy damping.
  double best_grid_j = 0;
  for (double q : {0.6, 0.9, 1.2})
    for (double kp : {50.0, 150.0, 300.0})
      for (double kd : {2.0, 5.0, 10.0}) {
        const Drop g = drop({{q, q}, {kp, kp}, {kd, kd}}, v);
        best_grid_j = std::max(best_grid_j, g.summary.regen_energy_j);
      }
  EXPECT_GT(o.summary.regen_energy_j, best_grid_j);
}

}  // namespace
}  // namespace springbok::trajectories
