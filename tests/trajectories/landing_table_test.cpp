// The compiled landing table: its grid, provenance, the run-time lookup (exact at the
// entries, linear between, refusing outside the range and for another leg).
#include <cmath>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "springbok/model/config_hash.hpp"
#include "springbok/model/leg_config.hpp"
#include "springbok/trajectories/landing_table.hpp"

namespace springbok::trajectories {
namespace {

std::uint64_t shipped_hash() {
  return model::leg_config_hash(model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml"));
}

TEST(LandingTable, CoversTheIssuesVelocityGridForTheShippedLeg) {
  const LandingTable& t = landing_table();
  ASSERT_EQ(t.num_entries, 13);  // 0.5 to 3.5 m/s in 0.25 m/s steps
  for (int i = 0; i < t.num_entries; ++i) EXPECT_DOUBLE_EQ(t.entries[i].impact_velocity_mps, 0.5 + 0.25 * i);
  EXPECT_EQ(t.provenance.leg_config_hash, shipped_hash()) << "regenerate with `make tables`";
  for (int i = 0; i < t.num_entries; ++i) {
    const LandingGains& g = t.entries[i].gains;
    for (int j = 0; j < 2; ++j) {
      EXPECT_GE(g.kp_nm_per_rad[j], 0.0);
      EXPECT_LE(g.kp_nm_per_rad[j], 4000.0);
      EXPECT_GE(g.kd_nm_s_per_rad[j], 0.0);
      EXPECT_LE(g.kd_nm_s_per_rad[j], 100.0);
    }
    EXPECT_GT(t.entries[i].predicted_regen_energy_j, 0.0);
  }
}

// The provenance names what made the table: our SQP (the solver of record) and a commit
// id, 40 hex digits, "-dirty" appended when it was made from uncommitted sources.
TEST(LandingTable, ProvenanceNamesTheSolverAndACommit) {
  const LandingTable& t = landing_table();
  EXPECT_STREQ(t.provenance.solver, "sqp");
  EXPECT_TRUE(std::regex_match(std::string(t.provenance.commit), std::regex("[0-9a-f]{40}(-dirty)?")))
      << t.provenance.commit;
}

TEST(LandingTable, BaselineIsTheHandChosenLanding) {
  const LandingGains& b = landing_table().baseline;
  for (int j = 0; j < 2; ++j) {
    EXPECT_EQ(b.q_landing_rad[j], 0.6);
    EXPECT_EQ(b.kp_nm_per_rad[j], 300.0);
    EXPECT_EQ(b.kd_nm_s_per_rad[j], 10.0);
  }
}

TEST(LandingTable, LookupIsExactAtEntriesAndLinearBetween) {
  const LandingTable& t = landing_table();
  const std::uint64_t h = shipped_hash();
  LandingGains g{};
  for (int i = 0; i < t.num_entries; ++i) {
    ASSERT_EQ(lookup_landing(t, h, t.entries[i].impact_velocity_mps, g), LandingLookup::kOk);
    for (int j = 0; j < 2; ++j) {
      EXPECT_EQ(g.kp_nm_per_rad[j], t.entries[i].gains.kp_nm_per_rad[j]);
      EXPECT_EQ(g.q_landing_rad[j], t.entries[i].gains.q_landing_rad[j]);
    }
  }
  const LandingEntry &a = t.entries[4], &b = t.entries[5];
  const double v = 0.25 * a.impact_velocity_mps + 0.75 * b.impact_velocity_mps;
  ASSERT_EQ(lookup_landing(t, h, v, g), LandingLookup::kOk);
  for (int j = 0; j < 2; ++j) {
    // 1e-12: one rounding of a product and a sum of O(1..1e3) values.
    EXPECT_NEAR(g.kd_nm_s_per_rad[j], 0.25 * a.gains.kd_nm_s_per_rad[j] + 0.75 * b.gains.kd_nm_s_per_rad[j], 1e-12 * 100);
    EXPECT_NEAR(g.q_landing_rad[j], 0.25 * a.gains.q_landing_rad[j] + 0.75 * b.gains.q_landing_rad[j], 1e-12);
  }
}

TEST(LandingTable, RefusesOutsideTheRangeAndAnotherLeg) {
  const LandingTable& t = landing_table();
  const std::uint64_t h = shipped_hash();
  LandingGains g{};
  EXPECT_EQ(lookup_landing(t, h, 0.49, g), LandingLookup::kBelowRange);
  EXPECT_EQ(lookup_landing(t, h, 3.51, g), LandingLookup::kAboveRange);
  EXPECT_EQ(lookup_landing(t, h, std::nan(""), g), LandingLookup::kNotFinite);
  EXPECT_EQ(lookup_landing(t, h ^ 1u, 2.7, g), LandingLookup::kWrongLeg);
  const std::string msg = landing_lookup_message(t, h ^ 1u, 2.7, LandingLookup::kWrongLeg);
  EXPECT_NE(msg.find("another leg"), std::string::npos) << msg;
  EXPECT_NE(landing_lookup_message(t, h, 3.9, LandingLookup::kAboveRange).find("3.9"), std::string::npos);
}

}  // namespace
}  // namespace springbok::trajectories
