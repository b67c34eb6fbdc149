// leg_sim on the command line: the must-show runs and the refusals of bad input.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_tool.hpp"

namespace springbok {
namespace {

namespace fs = std::filesystem;

class LegSimCli : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/leg_sim_cli_XXXXXX";
    ASSERT_TRUE(mkdtemp(tmpl));
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string cfg() const { return std::string(" --config ") + SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml"; }
  testing::ToolResult drop(const std::string& args) const {
    return testing::run_tool(std::string(LEG_SIM_EXE) + " drop" + args + " --json " + dir_ + "/d.json --csv " + dir_ +
                             "/d.csv");
  }
  std::size_t files() const { return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator())); }
  std::string dir_;
};

TEST_F(LegSimCli, MustShowDrop) {
  const auto r = drop(cfg() + " --height 0.5 --q-landing 0.6,0.6 --kp 300,300 --kd 10,10");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream f(dir_ + "/d.json");
  const auto j = nlohmann::json::parse(f);
  for (const char* key : {"touchdown_time_s", "impact_velocity_mps", "impulse_ns", "energy_lost_at_impact_j",
                          "peak_normal_force_n", "regen_energy_j", "net_battery_energy_j", "max_abs_iq_a",
                          "end_stop_hits", "settled", "final_hip_height_m"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["touchdown_time_s"].get<double>(), std::sqrt(2 * 0.5 / 9.81), 1e-6);
  EXPECT_NEAR(j["impact_velocity_mps"].get<double>(), std::sqrt(2 * 9.81 * 0.5), 1e-5);
  EXPECT_GT(j["regen_energy_j"].get<double>(), 0.0);
  EXPECT_TRUE(fs::file_size(dir_ + "/d.csv") > 1000);
}

TEST_F(LegSimCli, DropPlotIsWritten) {
  const auto r = testing::run_tool(std::string(LEG_SIM_EXE) + " drop" + cfg() +
                                   " --height 0.3 --q-landing 0.6,1.2 --kp 100,100 --kd 5,5 --plot " + dir_ + "/d.png");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_GT(fs::file_size(dir_ + "/d.png"), 10000u);
  EXPECT_EQ(files(), 1u) << "no temporary files left behind";
}

TEST_F(LegSimCli, SameSeedGivesIdenticalCsvFiles) {
  const std::string base = std::string(LEG_SIM_EXE) + " drop" + cfg() +
                           " --height 0.2 --q-landing 0.6,1.2 --kp 100,100 --kd 5,5 --duration 0.5 --seed 7 --csv ";
  ASSERT_EQ(testing::run_tool(base + dir_ + "/a.csv").exit_code, 0);
  ASSERT_EQ(testing::run_tool(base + dir_ + "/b.csv").exit_code, 0);
  auto slurp = [](const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  const std::string a = slurp(dir_ + "/a.csv");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == slurp(dir_ + "/b.csv"));
}

struct BadInput {
  const char* args;
  const char* flag;
  const char* range;  ///< part of the message naming what is allowed
};

TEST_F(LegSimCli, BadInputIsRefusedWithExit2AndNoOutput) {
  const std::string ok_q = " --q-landing 0.6,0.6", ok_k = " --kp 300,300 --kd 10,10";
  const BadInput cases[] = {
      {" --height -1 --q-landing 0.6,0.6 --kp 300,300 --kd 10,10", "--height", "(0, 5] m"},
      {" --height abc --q-landing 0.6,0.6 --kp 300,300 --kd 10,10", "--height", "(0, 5] m"},
      {" --height nan --q-landing 0.6,0.6 --kp 300,300 --kd 10,10", "--height", "(0, 5] m"},
      {" --height 0 --q-landing 0.6,0.6 --kp 300,300 --kd 10,10", "--height", "(0, 5] m"},
      {" --height 0.5 --q-landing 3.0,0.6 --kp 300,300 --kd 10,10", "--q-landing", "[-2.4, 2.4]"},
      {" --height 0.5 --q-landing 0.6,-2.5 --kp 300,300 --kd 10,10", "--q-landing", "[-2.4, 2.4]"},
      {" --height 0.5 --q-landing 0.6 --kp 300,300 --kd 10,10", "--q-landing", "hip,knee"},
      {" --height 0.5 --q-landing 0.6,inf --kp 300,300 --kd 10,10", "--q-landing", "finite"},
      {" --height 0.5 --q-landing 0.6,0.6 --kp -5,300 --kd 10,10", "--kp", "[0, 10000]"},
      {" --height 0.5 --q-landing 0.6,0.6 --kp 300,300 --kd 10,-1", "--kd", "[0, 1000]"},
      {" --height 0.5 --q-landing 0.6,0.6 --kp 300,300 --kd NaN,1", "--kd", "finite"},
      {" --height 0.5 --q-landing 0.6,0.6 --kp 300,300 --kd 10,10 --duration -2", "--duration", "(0, 60] s"},
  };
  for (const BadInput& c : cases) {
    const auto r = drop(cfg() + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.flag), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.range), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(files(), 0u) << c.args << ": partial output";
  }
  // Missing config files.
  auto r = drop(" --config /nonexistent/leg.yaml --height 0.5" + ok_q + ok_k);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--config"), std::string::npos) << r.output;
  r = drop(cfg() + " --sim-config /nonexistent/sim.yaml --height 0.5" + ok_q + ok_k);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--sim-config"), std::string::npos) << r.output;
  // A flag missing entirely.
  r = drop(cfg() + " --q-landing 0.6,0.6" + ok_k);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--height"), std::string::npos) << r.output;
  // A config with a typo is refused with its key.
  std::ofstream(dir_ + "/../leg_sim_cli_bad_sim.yaml") << "integrator: {relative_tolerance: 1e-10}\n";
  r = drop(cfg() + " --sim-config " + dir_ + "/../leg_sim_cli_bad_sim.yaml --height 0.5" + ok_q + ok_k);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("integrator"), std::string::npos) << r.output;
  fs::remove(dir_ + "/../leg_sim_cli_bad_sim.yaml");
  EXPECT_EQ(files(), 0u);
}

std::vector<std::vector<std::string>> read_table(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(f, line)) {
    std::vector<std::string> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(cell);
    rows.push_back(row);
  }
  return rows;
}

// One file for two outputs, or an output on the leg config: refused before simulating,
// exit 2, both flags named, the existing file untouched (drop --json F --csv F used to
// leave F holding the CSV; excite --out X.yaml replaced the config X.yaml).
TEST_F(LegSimCli, AnOutputOnAnotherOutputOrOnTheConfigIsRefused) {
  const std::string f = dir_ + "/f.json";
  std::ofstream(f) << "{\"good\": true}\n";
  const auto same = testing::run_tool(std::string(LEG_SIM_EXE) + " drop" + cfg() + " --height 0.3 --landing baseline --json " + f +
                                      " --csv " + dir_ + "/./f.json");
  EXPECT_EQ(same.exit_code, 2) << same.output;
  EXPECT_NE(same.output.find("--csv"), std::string::npos) << same.output;
  EXPECT_NE(same.output.find("same file as --json"), std::string::npos) << same.output;
  std::ifstream in(f);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "{\"good\": true}\n");
  const std::string leg = dir_ + "/leg.yaml";
  fs::copy_file(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml", leg);
  const auto size = fs::file_size(leg);
  const auto over = testing::run_tool(std::string(LEG_SIM_EXE) + " excite --config " + leg + " --out " + leg);
  EXPECT_EQ(over.exit_code, 2) << over.output;
  EXPECT_NE(over.output.find("--out: " + leg + " is the input --config"), std::string::npos) << over.output;
  EXPECT_EQ(fs::file_size(leg), size);
  EXPECT_EQ(files(), 2u) << "no temporary left";
}

// --seed must be a whole number (1.5 used to run as seed 1); drop-sweep's optimised
// row names --include-optimized, the flag the user gave (was "--landing optimized").
TEST_F(LegSimCli, FractionalSeedAndTheSweepsOptimizedRowNameTheirFlags) {
  const auto seed = drop(cfg() + " --height 0.3 --landing baseline --seed 1.5");
  EXPECT_EQ(seed.exit_code, 2) << seed.output;
  EXPECT_NE(seed.output.find("--seed: expected a whole number"), std::string::npos) << seed.output;
  EXPECT_EQ(drop(cfg() + " --height 0.3 --landing baseline --seed 7").exit_code, 0);
  // 3 m: an impact velocity of 7.7 m/s, above the landing table's range.
  const auto sweep = testing::run_tool(std::string(LEG_SIM_EXE) + " drop-sweep" + cfg() + " --height 3 --include-optimized --out-dir " + dir_);
  EXPECT_EQ(sweep.exit_code, 2) << sweep.output;
  EXPECT_NE(sweep.output.find("leg_sim: error: --include-optimized: impact velocity above"), std::string::npos) << sweep.output;
  EXPECT_EQ(sweep.output.find("--landing"), std::string::npos) << sweep.output;
}

TEST_F(LegSimCli, DropSweepStraightLegHasTheLargestImpactLoss) {
  const auto r = testing::run_tool(std::string(LEG_SIM_EXE) + " drop-sweep" + cfg() + " --out-dir " + dir_);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"fig6_table.csv", "fig7_table.csv", "drop_sweep.json", "drop_sweep_timeseries.csv"})
    EXPECT_TRUE(fs::exists(dir_ + "/" + f)) << f;
  for (const char* f : {"fig6_regen.png", "fig7_regen.png"}) EXPECT_GT(fs::file_size(dir_ + "/" + f), 10000u) << f;
  const auto t6 = read_table(dir_ + "/fig6_table.csv");
  ASSERT_EQ(t6.size(), 7u);
  const auto& h = t6[0];
  const auto col = static_cast<std::size_t>(std::find(h.begin(), h.end(), "energy_lost_at_impact_j") - h.begin());
  ASSERT_LT(col, h.size());
  double worst = -1;
  std::string worst_case;
  for (std::size_t i = 1; i < t6.size(); ++i) {
    const double e = std::stod(t6[i][col]);
    if (e > worst) {
      worst = e;
      worst_case = t6[i][0];
    }
  }
  EXPECT_EQ(worst_case, "n.0");
  // Fig. 7: the stiffest setting recovers the least energy.
  const auto t7 = read_table(dir_ + "/fig7_table.csv");
  ASSERT_EQ(t7.size(), 5u);
  const auto rcol = static_cast<std::size_t>(std::find(t7[0].begin(), t7[0].end(), "regen_energy_j") - t7[0].begin());
  EXPECT_LT(std::stod(t7[4][rcol]), std::stod(t7[1][rcol]));
}

}  // namespace
}  // namespace springbok
