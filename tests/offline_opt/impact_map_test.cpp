// The impact-ratio map (paper Fig. 5) and its command line.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "run_tool.hpp"
#include "springbok/model/impact.hpp"
#include "springbok/offline_opt/impact_map.hpp"

namespace springbok::offline_opt {
namespace {

namespace fs = std::filesystem;
const std::string kConfig = SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml";
const std::string kTool = OFFLINE_OPT_BINARY;

model::Model paper_leg() { return model::Model::from_config(model::load_leg_config(kConfig)); }

TEST(ImpactMap, StraightLegIsTheWorstOfThePapersSixConfigurations) {
  const model::Model m = paper_leg();
  const double straight = std::abs(model::impact_ratio_vertical_impulse(m, 0.0, 0.0));
  for (std::size_t i = 1; i < kPaperLandingConfigurations.size(); ++i) {
    const auto [qh, qk] = kPaperLandingConfigurations[i];
    EXPECT_LT(std::abs(model::impact_ratio_vertical_impulse(m, qh, qk)), straight) << "n." << i;
  }
}

TEST(ImpactMap, GridCoversBothJointRangesAndEveryValueIsAStoppingImpulse) {
  const model::Model m = paper_leg();
  const auto rows = compute_impact_map(m, 101);
  ASSERT_EQ(rows.size(), 101u * 101u);
  EXPECT_DOUBLE_EQ(rows.front().q_hip_rad, -2.4);
  EXPECT_DOUBLE_EQ(rows.back().q_knee_rad, 2.4);
  for (const auto& r : rows) {
    // A vertical fall is stopped by a push: rho < 0, and no configuration can stop
    // more than the whole leg's mass.
    EXPECT_LT(r.impact_ratio, 0.0);
    EXPECT_GE(r.impact_ratio, -m.total_mass_kg * (1 + 1e-9));
    // Sticking needs at least the vertical impulse: it also stops the tangential slip.
    EXPECT_LE(r.impact_ratio_sticking, r.impact_ratio + 1e-9);
  }
}

class ImpactMapCli : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() / ("springbok_impact_map_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  bool only_expected_files(std::initializer_list<std::string> names) {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
      ++n;
      if (std::find(names.begin(), names.end(), e.path().filename().string()) == names.end()) return false;
    }
    return n == names.size();
  }
};

TEST_F(ImpactMapCli, WritesAtLeastTenThousandRowsAndNamesTheWorstConfiguration) {
  const std::string csv = (dir / "map.csv").string();
  const auto r = testing::run_tool(kTool + " impact-map --config " + kConfig + " --out " + csv);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(csv);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "q_hip,q_knee,impact_ratio,impact_ratio_sticking");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_GE(rows, 10000);
  EXPECT_NE(r.output.find("worst impact of the six: n.0"), std::string::npos) << r.output;
  EXPECT_TRUE(only_expected_files({"map.csv"}));
}

// A plot that fails leaves every output as it was (the CSV used to be renamed into
// place before the plot ran) and is reported in one line naming the plot and the
// script's error. The failure: a matplotlib on PYTHONPATH whose import raises.
TEST_F(ImpactMapCli, AFailedPlotWritesNothingAndSaysWhyInOneLine) {
  fs::create_directories(dir / "fake" / "matplotlib");
  std::ofstream(dir / "fake" / "matplotlib" / "__init__.py") << "raise ImportError('fake matplotlib for the test')\n";
  const std::string csv = (dir / "map.csv").string();
  std::ofstream(csv) << "an earlier good map\n";
  const auto r = testing::run_tool("PYTHONPATH=" + (dir / "fake").string() + " " + kTool + " impact-map --config " + kConfig +
                                   " --resolution 3 --out " + csv + " --plot " + (dir / "map.png").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const auto error_at = r.output.find("offline_opt: error: ");
  ASSERT_NE(error_at, std::string::npos) << r.output;
  const std::string error = r.output.substr(error_at);
  EXPECT_EQ(std::count(error.begin(), error.end(), '\n'), 1) << "one line: " << error;
  EXPECT_NE(error.find("--plot " + (dir / "map.png").string()), std::string::npos) << error;
  EXPECT_NE(error.find("plot_impact_map.py"), std::string::npos) << error;
  EXPECT_NE(error.find("ImportError: fake matplotlib for the test"), std::string::npos) << error;
  EXPECT_EQ(r.output.find("Traceback"), std::string::npos) << r.output;
  std::ifstream in(csv);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "an earlier good map\n");
  EXPECT_TRUE(only_expected_files({"map.csv", "fake"})) << "no PNG, no temporary";
}

// --out F --plot F used to exit 0 with the CSV gone (the PNG renamed over it); and
// calibrate-friction --json onto its --log replaced the log. Both refused, exit 2.
TEST_F(ImpactMapCli, AnOutputOnAnotherOutputOrOnTheInputIsRefused) {
  const std::string f = (dir / "f").string();
  std::ofstream(f) << "an earlier file\n";
  const auto same = testing::run_tool(kTool + " impact-map --config " + kConfig + " --resolution 3 --out " + f + " --plot " + f);
  EXPECT_EQ(same.exit_code, 2) << same.output;
  EXPECT_NE(same.output.find("--plot: " + f + " is the same file as --out"), std::string::npos) << same.output;
  const auto log = testing::run_tool(kTool + " calibrate-friction --config " + kConfig + " --log " + f + " --json " + f);
  EXPECT_EQ(log.exit_code, 2) << log.output;
  EXPECT_NE(log.output.find("--json: " + f + " is the input --log"), std::string::npos) << log.output;
  std::ifstream in(f);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "an earlier file\n");
  EXPECT_TRUE(only_expected_files({"f"}));
}

TEST_F(ImpactMapCli, BadInputIsRefusedWithExitCodeTwoAndNoFileLeft) {
  const std::string out = (dir / "map.csv").string();
  struct Case {
    std::string args, words;
  } cases[] = {
      {"impact-map --config " + kConfig + " --out " + out + " --bogus", "--bogus"},
      {"impact-map --config /nonexistent.yaml --out " + out, "/nonexistent.yaml"},
      {"impact-map --config " + dir.string() + " --out " + out, "directory"},
      {"impact-map --config " + kConfig + " --out " + dir.string(), "directory"},
      {"impact-map --config " + kConfig + " --out /nonexistent_dir/map.csv", "/nonexistent_dir"},
      {"impact-map --config " + kConfig + " --out " + out + " --resolution 1", "--resolution"},
      {"impact-map --config " + kConfig + " --out " + out + " --resolution many", "--resolution"},
      {"impact-map --config " + kConfig, "--out"},
      {"", "subcommand"},
  };
  for (const auto& c : cases) {
    const auto r = testing::run_tool(kTool + " " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.words), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_TRUE(only_expected_files({})) << c.args;
  }
}

TEST_F(ImpactMapCli, ConfigErrorsNameTheKeyAndLine) {
  std::ifstream in(kConfig);
  std::stringstream text;
  text << in.rdbuf();
  const std::string bad = (dir / "leg.yaml").string();
  std::ofstream(bad) << text.str() << "unknown_section: 1\n";
  const auto r = testing::run_tool(kTool + " impact-map --config " + bad + " --out " + (dir / "map.csv").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown_section: unknown key"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(bad + ":"), std::string::npos) << r.output;
  EXPECT_TRUE(only_expected_files({"leg.yaml"}));
}

}  // namespace
}  // namespace springbok::offline_opt
