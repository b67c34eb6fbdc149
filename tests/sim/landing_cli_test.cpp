// leg_sim drop --landing optimized|baseline and drop-sweep --include-optimized: the
// landing comes from the compiled landing table (or its baseline), bad combinations
// and out-of-table drops are refused with exit 2.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_tool.hpp"
#include "springbok/model/config_hash.hpp"
#include "springbok/model/leg_config.hpp"
#include "springbok/model/leg_model.hpp"
#include "springbok/trajectories/landing_table.hpp"

namespace springbok {
namespace {

namespace fs = std::filesystem;

class LandingCli : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/leg_sim_landing_XXXXXX";
    ASSERT_TRUE(mkdtemp(tmpl));
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }
  testing::ToolResult drop(const std::string& args) const {
    return testing::run_tool(std::string(LEG_SIM_EXE) + " drop --config " SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml" + args +
                             " --json " + dir_ + "/d.json --duration 1.0");
  }
  nlohmann::json result() const {
    std::ifstream f(dir_ + "/d.json");
    return nlohmann::json::parse(f);
  }
  std::string dir_;
};

TEST_F(LandingCli, BaselineUsesTheHandChosenLanding) {
  const auto r = drop(" --height 0.3716 --landing baseline");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = result();
  EXPECT_EQ(j["landing"], "baseline");
  EXPECT_EQ(j["q_landing_rad"][0].get<double>(), 0.6);
  EXPECT_EQ(j["kp_nm_per_rad"][1].get<double>(), 300.0);
  EXPECT_EQ(j["kd_nm_s_per_rad"][0].get<double>(), 10.0);
}

TEST_F(LandingCli, OptimizedUsesTheTableAtTheDropsImpactVelocity) {
  const auto r = drop(" --height 0.3716 --landing optimized");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = result();
  const model::LegConfig leg = model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");
  trajectories::LandingGains g{};
  ASSERT_EQ(trajectories::lookup_landing(trajectories::landing_table(), model::leg_config_hash(leg),
                                         std::sqrt(2 * leg.gravity_mps2 * 0.3716), g),
            trajectories::LandingLookup::kOk);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(j["q_landing_rad"][i].get<double>(), g.q_landing_rad[i]);
    EXPECT_EQ(j["kp_nm_per_rad"][i].get<double>(), g.kp_nm_per_rad[i]);
    EXPECT_EQ(j["kd_nm_s_per_rad"][i].get<double>(), g.kd_nm_s_per_rad[i]);
  }
}

// Where the foot is (the foot placement): the JSON's touchdown tip x is model/'s tip x
// of the landing configuration (the free fall keeps the joints there: 1e-9 m), and with
// the rigid stance the tip stays put to the end (drift 1e-6 m, a thousandth of the
// pairing tolerance; the simulator projects drift beyond 1e-9 m at every tick).
TEST_F(LandingCli, DropReportsWhereTheFootTouchesDownAndStays) {
  const auto r = drop(" --height 0.3716 --landing baseline");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = result();
  const model::Model m = model::Model::from_config(model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml"));
  model::Kinematics k;
  model::forward_kinematics<double>(m, model::Vec3(0.0, 0.6, 0.6), model::Vec3::Zero(), k);
  const double x0 = j["touchdown_tip_x_from_hip_m"].get<double>();
  EXPECT_NEAR(x0, k.tip.x() - k.hip.x(), 1e-9);
  EXPECT_NEAR(j["final_tip_x_from_hip_m"].get<double>(), x0, 1e-6);
  EXPECT_LE(j["max_tip_x_drift_m"].get<double>(), 1e-6);
}

TEST_F(LandingCli, RefusesDropsOutsideTheTableAndMixedFlags) {
  auto r = drop(" --height 0.7 --landing optimized");  // 3.7 m/s, the table ends at 3.5
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("above the landing table's range"), std::string::npos) << r.output;
  r = drop(" --height 0.3716 --landing optimized --kp 10,10");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--landing"), std::string::npos) << r.output;
  r = drop(" --height 0.3716 --landing fancy");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--landing"), std::string::npos) << r.output;
  r = drop(" --height 0.3716");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--q-landing"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace springbok
