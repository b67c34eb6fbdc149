// The compiled thrust tables: provenance refuses another leg; every shipped table is
// built for the shipped leg and is physically sane.
#include <cmath>

#include <gtest/gtest.h>

#include "springbok/model/config_hash.hpp"
#include "springbok/trajectories/thrust_table.hpp"

namespace springbok::trajectories {
namespace {

const std::uint64_t kShippedLeg = model::leg_config_hash(model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml"));

TEST(ThrustTable, ProvenanceRefusesATableBuiltForAnotherLeg) {
  ThrustSample sample{};
  const ThrustTable table{"synthetic", {kShippedLeg ^ 1, 0, "sqp", "", "test"}, 0.001, 1, 1, &sample, 0.4, 2.8, 3.0};
  const std::string why = check_table_leg(table, kShippedLeg);
  EXPECT_NE(why.find("synthetic"), std::string::npos) << why;
  EXPECT_NE(why.find("another leg"), std::string::npos) << why;
  const ThrustTable ours{"synthetic", {kShippedLeg, 0, "sqp", "", "test"}, 0.001, 1, 1, &sample, 0.4, 2.8, 3.0};
  EXPECT_EQ(check_table_leg(ours, kShippedLeg), "");
}

TEST(ThrustTable, TheLegHashSeesEveryValueButNotTheFileLayout) {
  model::LegConfig c = model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");
  c.source = "elsewhere.yaml";
  EXPECT_EQ(model::leg_config_hash(c), kShippedLeg);
  c.actuators[1].static_friction_nm += 1e-9;
  EXPECT_NE(model::leg_config_hash(c), kShippedLeg);
}

TEST(ThrustTable, ShippedTablesAreForTheShippedLeg) {
  const model::LegConfig leg = model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");
  for (const ThrustTable* t : thrust_tables()) {
    SCOPED_TRACE(t->name);
    EXPECT_EQ(check_table_leg(*t, kShippedLeg), "");
    EXPECT_EQ(find_thrust_table(t->name), t);
    ASSERT_GT(t->num_samples, t->stance_samples);
    for (const ThrustSample& s : t->all())
      for (int j = 0; j < 2; ++j) {
        // The drive's command is the plan's current through Kt and the gear (the
        // MIT drive's own conversion); printed round-trip exact, so equal to rounding.
        const double kt_over_eta = leg.actuators[j].kt_nm_per_a * leg.actuators[j].gear_ratio;
        EXPECT_NEAR(s.drive_torque_ff_nm[j], s.iq_a[j] * kt_over_eta, 1e-12 * kt_over_eta * 50);
      }
    ASSERT_GT(t->dt_s, 0.0);
    // The stance starts at rest and the last sample is the apex the table promises.
    EXPECT_EQ(t->samples[0].v_rad_per_s[0], 0.0);
    EXPECT_EQ(t->samples[0].v_rad_per_s[1], 0.0);
    EXPECT_GT(t->planned_apex_tip_height_m, 0.0);
    EXPECT_NEAR(t->planned_impact_velocity_mps, std::sqrt(2 * leg.gravity_mps2 * t->planned_apex_tip_height_m), 1e-12);
  }
  EXPECT_EQ(find_thrust_table("no-such-table"), nullptr);
}

// Every sample of a shipped table within the drive limits: the refined 1 ms solve puts
// them on every sample (the re-sampled coarse optimum asked 50.4-51.5 A between its
// nodes). 1e-6 relative: the refined solve meets its bounds to Ipopt's tolerance.
TEST(ThrustTable, ShippedTablesStayWithinTheDriveLimits) {
  const model::LegConfig leg = model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");
  for (const ThrustTable* t : thrust_tables()) {
    SCOPED_TRACE(t->name);
    for (const ThrustSample& s : t->all())
      for (int j = 0; j < 2; ++j) {
        EXPECT_LE(std::abs(s.iq_a[j]), leg.actuators[j].peak_current_a * (1 + 1e-6));
        EXPECT_LE(std::abs(s.v_rad_per_s[j]), leg.joints[j].velocity_limit_rad_per_s);
        EXPECT_LE(std::abs(s.tau_ff_nm[j]), leg.joints[j].torque_limit_nm * (1 + 1e-6));
      }
  }
}

}  // namespace
}  // namespace springbok::trajectories
