// The foot-placement pairing check (trajectories/stance_placement.hpp): tip x from
// model/'s kinematics, the shipped landing table at the stance tip x of landing.yaml, the
// shipped thrust tables against it, a synthetic mismatch refused with its message, and
// no allocation in the check the executive's constructor calls.
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "counting_allocator.hpp"
#include "springbok/model/leg_config.hpp"
#include "springbok/trajectories/stance_placement.hpp"

namespace springbok::trajectories {
namespace {

model::Model shipped_leg() { return model::Model::from_config(model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml")); }

double configured_stance_tip_x(const char* file) {
  return YAML::LoadFile(std::string(SPRINGBOK_CONFIG_DIR "/") + file)["stance"]["tip_x_from_hip_m"].as<double>();
}

// A thrust table of one sample at pose q (all the check reads is the start pose).
struct OneSampleThrust {
  ThrustSample sample{};
  ThrustTable table{};
  OneSampleThrust(const char* name, double q_hip, double q_knee) {
    sample.q_rad[0] = q_hip;
    sample.q_rad[1] = q_knee;
    table.name = name;
    table.provenance = {0, 0, "test", "", "synthetic-thrust"};
    table.dt_s = 0.001;
    table.stance_samples = table.num_samples = 1;
    table.samples = &sample;
  }
};

// The hip angle that puts the tip at x with the knee at q_knee: Newton on model/'s tip x
// (d tip_x / d q_hip is ~0.4 m/rad here, far from zero; 1e-13 m is rounding level).
double hip_angle_for_tip_x(const model::Model& m, double q_hip, double q_knee, double x) {
  for (int it = 0; it < 50; ++it) {
    double q[2] = {q_hip, q_knee}, qh[2] = {q_hip + 1e-7, q_knee};
    const double f = tip_x_from_hip_m(m, q) - x;
    if (std::abs(f) < 1e-13) break;
    q_hip -= f / ((tip_x_from_hip_m(m, qh) - tip_x_from_hip_m(m, q)) / 1e-7);
  }
  return q_hip;
}

TEST(StancePlacement, TipXIsModelsKinematics) {
  const model::Model m = shipped_leg();
  for (const auto& q : {std::array<double, 2>{0.6, 0.6}, {1.44, 2.13}, {1.04, 1.65}, {-0.3, 0.2}}) {
    model::Kinematics k;
    model::forward_kinematics<double>(m, model::Vec3(0.37, q[0], q[1]), model::Vec3::Zero(), k);
    EXPECT_EQ(tip_x_from_hip_m(m, q.data()), k.tip.x() - k.hip.x());
  }
}

// Every entry touches down at landing.yaml's stance tip x to the solver's feasibility
// tolerance (1e-6 m on that row). The lookup's linear blends between entries leave the
// curve tip x = const by its second order in the configuration step: measured 0.30 mm
// at worst (1.125 m/s, where the entries 1.0 and 1.25 m/s differ by 0.15 rad), so the
// table fits a start pose at the stance tip x with the blends included.
TEST(StancePlacement, ShippedLandingTableTouchesDownAtTheStanceTipX) {
  const model::Model m = shipped_leg();
  const double x = configured_stance_tip_x("landing.yaml");
  const LandingTable& t = landing_table();
  double worst_entry = 0;
  for (int i = 0; i < t.num_entries; ++i)
    worst_entry = std::max(worst_entry, std::abs(tip_x_from_hip_m(m, t.entries[i].gains.q_landing_rad) - x));
  EXPECT_LE(worst_entry, 1e-6);
  OneSampleThrust at_x("at_stance_x", 0, 0);
  at_x.sample.q_rad[0] = hip_angle_for_tip_x(m, 1.0, 1.6, x);
  at_x.sample.q_rad[1] = 1.6;
  const StancePlacement p = stance_placement(at_x.table, t, m);
  std::printf("landing table: entries within %.2e m of tip x %+.3f m; with the blends %+.3e .. %+.3e m\n", worst_entry, x,
              p.landing_tip_x_min_m, p.landing_tip_x_max_m);
  EXPECT_TRUE(p.fits) << check_stance_placement(at_x.table, t, m);
}

// The shipped pair: every compiled thrust table against the compiled landing table.
TEST(StancePlacement, ShippedThrustTablesFitTheShippedLandingTable) {
  const model::Model m = shipped_leg();
  ASSERT_FALSE(thrust_tables().empty());
  for (const ThrustTable* t : thrust_tables()) {
    const StancePlacement p = stance_placement(*t, landing_table(), m);
    std::printf("thrust table '%s': start tip x %+.5f m, landing %+.5f .. %+.5f m, worst offset %.5f m\n", t->name,
                p.thrust_tip_x_m, p.landing_tip_x_min_m, p.landing_tip_x_max_m, p.worst_offset_m);
    EXPECT_EQ(check_stance_placement(*t, landing_table(), m), "");
  }
}

// A thrust table whose start pose puts the tip 2 mm beside the landing table's is refused,
// the message naming both tables, both tip x values and the tolerance; 0.5 mm beside fits.
TEST(StancePlacement, SyntheticMismatchIsRefusedWithTheMessage) {
  const model::Model m = shipped_leg();
  const LandingTable& landing = landing_table();
  const double x0 = tip_x_from_hip_m(m, landing.entries[0].gains.q_landing_rad);
  OneSampleThrust off("synthetic_offset", 0, 0);
  off.sample.q_rad[1] = 2.1;
  off.sample.q_rad[0] = hip_angle_for_tip_x(m, 1.4, 2.1, x0 + 0.002);
  const StancePlacement p = stance_placement(off.table, landing, m);
  EXPECT_FALSE(p.fits);
  EXPECT_FALSE(stance_placement_fits(off.table, landing, m));
  EXPECT_NEAR(p.thrust_tip_x_m, x0 + 0.002, 1e-12);
  EXPECT_GE(p.worst_offset_m, 0.002 - 1e-5);  // the blends may sit a little further off
  const std::string msg = check_stance_placement(off.table, landing, m);
  std::printf("%s\n", msg.c_str());
  char thrust_x[32], tol[32];
  std::snprintf(thrust_x, sizeof thrust_x, "%+.4f m", p.thrust_tip_x_m);
  std::snprintf(tol, sizeof tol, "%.4f m", kStancePlacementToleranceM);
  for (const std::string& part : {std::string("'synthetic_offset'"), std::string("synthetic-thrust"),
                                  std::string(landing.provenance.commit), std::string(thrust_x), std::string(tol)})
    EXPECT_NE(msg.find(part), std::string::npos) << "missing '" << part << "' in: " << msg;
  char landing_x[32];
  std::snprintf(landing_x, sizeof landing_x, "%+.4f", p.landing_tip_x_min_m);
  EXPECT_NE(msg.find(landing_x), std::string::npos) << msg;

  OneSampleThrust near("synthetic_near", 0, 0);
  near.sample.q_rad[1] = 2.1;
  near.sample.q_rad[0] = hip_angle_for_tip_x(m, 1.4, 2.1, x0 + 0.0005);
  EXPECT_TRUE(stance_placement_fits(near.table, landing, m));
  EXPECT_EQ(check_stance_placement(near.table, landing, m), "");
}

TEST(StancePlacement, EmptyLandingTableNeverFits) {
  const model::Model m = shipped_leg();
  const LandingTable empty{landing_table().provenance, 0, nullptr, landing_table().baseline};
  OneSampleThrust t("any", 1.4, 2.1);
  EXPECT_FALSE(stance_placement_fits(t.table, empty, m));
  EXPECT_NE(check_stance_placement(t.table, empty, m).find("no entries"), std::string::npos);
}

// What the executive's constructor calls allocates nothing.
TEST(StancePlacement, CheckAllocatesNothing) {
  const model::Model m = shipped_leg();
  OneSampleThrust t("shin_vertical", 0.6, 0.6);  // tip x -0.169 m: refused
  testing::reset_allocations();
  testing::count_allocations(true);
  const bool fits = stance_placement_fits(t.table, landing_table(), m);
  const StancePlacement p = stance_placement(*thrust_tables()[0], landing_table(), m);
  testing::count_allocations(false);
  EXPECT_EQ(testing::allocations(), 0);
  EXPECT_FALSE(fits);
  EXPECT_TRUE(std::isfinite(p.worst_offset_m));
}

}  // namespace
}  // namespace springbok::trajectories
