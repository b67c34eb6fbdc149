// leg_sim cyclic, campaign, excite and offline_opt calibrate-friction on the command
// line: the must-show numbers and the refusals of bad input.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_tool.hpp"

namespace springbok {
namespace {

namespace fs = std::filesystem;

class CyclicCli : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/leg_sim_cyclic_XXXXXX";
    ASSERT_TRUE(mkdtemp(tmpl));
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }
  static std::string leg() { return std::string(" --config ") + SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml"; }
  testing::ToolResult leg_sim(const std::string& args) const { return testing::run_tool(std::string(LEG_SIM_EXE) + " " + args); }
  nlohmann::json read_json(const std::string& name) const {
    std::ifstream f(dir_ + "/" + name);
    return nlohmann::json::parse(f);
  }
  std::size_t files() const { return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator())); }
  std::string dir_;
};

// The must-show: 15 jumps with each landing, no fault, no end-stop hit,
// every touchdown seen within 5 ms (the bound; one 1 kHz tick is 1 ms), every
// apex within 5 % of the table's plan, and the optimised landing regenerating >= 4x
// the baseline's energy.
TEST_F(CyclicCli, FifteenJumpsOptimisedAgainstBaseline) {
  const auto r = leg_sim("cyclic" + leg() + " --jumps 15 --compare --json " + dir_ + "/c.json --csv " + dir_ +
                         "/c.csv --plot " + dir_ + "/c.png");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json("c.json");
  for (const char* run : {"optimized", "baseline"}) {
    SCOPED_TRACE(run);
    const auto& o = j[run];
    for (const char* key : {"jumps_completed", "faults", "touchdown_detection_delay_ms", "regen_energy_j",
                            "total_regen_energy_j", "apex_tip_height_m"})
      ASSERT_TRUE(o.contains(key)) << key;
    EXPECT_EQ(o["jumps_completed"].get<int>(), 15);
    EXPECT_TRUE(o["faults"].empty()) << o["faults"].dump();
    EXPECT_EQ(o["end_stop_hits"].get<int>(), 0);
    EXPECT_EQ(o["false_touchdown_detections"].get<int>(), 0);
    EXPECT_EQ(o["false_liftoff_detections"].get<int>(), 0);
    ASSERT_EQ(o["touchdown_detection_delay_ms"].size(), 15u);
    for (double d : o["touchdown_detection_delay_ms"]) {
      EXPECT_GE(d, 0.0);
      EXPECT_LE(d, 5.0);
    }
    const double plan = o["planned_apex_tip_height_m"].get<double>();
    for (double a : o["apex_tip_height_m"]) EXPECT_NEAR(a, plan, 0.05 * plan);
    double sum = 0;
    for (double e : o["regen_energy_j"]) sum += e;
    EXPECT_NEAR(sum, o["total_regen_energy_j"].get<double>(), 1e-9 * std::max(1.0, sum));
  }
  EXPECT_GE(j["regen_ratio_optimized_over_baseline"].get<double>(), 4.0);
  EXPECT_GT(fs::file_size(dir_ + "/c.png"), 10000u);
  EXPECT_EQ(files(), 3u) << "json, csv, png and no temporary files";
}

// A small seeded campaign (the 200-run one is in docs/cyclic.md): no fall, every fault
// latched and damped; the same seed gives the same outcomes.
TEST_F(CyclicCli, SmallCampaignIsSafeAndReproducible) {
  const std::string args = "campaign" + leg() + " --runs 3 --jumps 2 --seed 11 --json ";
  auto r = leg_sim(args + dir_ + "/a.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(leg_sim(args + dir_ + "/b.json").exit_code, 0);
  const auto a = read_json("a.json"), b = read_json("b.json");
  const auto& all = a["all"];
  EXPECT_EQ(all["runs"].get<int>(), 3);
  EXPECT_EQ(all["falls"].get<int>(), 0);
  EXPECT_EQ(all["faults"].get<int>(), all["faults_latched_and_damped"].get<int>());
  for (std::size_t i = 0; i < a["runs"].size(); ++i) {
    EXPECT_EQ(a["runs"][i]["total_regen_energy_j"], b["runs"][i]["total_regen_energy_j"]);
    EXPECT_EQ(a["runs"][i]["faults"], b["runs"][i]["faults"]);
    EXPECT_NEAR(std::abs(a["runs"][i]["ground_height_m"].get<double>()), 0.02, 1e-15);
  }
}

// Run 57 of the seed-1 campaign (ground 2 cm higher, every body 5-9 % lighter) fell on
// the knee: its third counter-movement unloads the sliding foot to zero force, the
// simulator lifted it off on the ground and, the flight's touchdown root starting at
// zero, never saw the tip turn back into the ground; the tip sank 0.4 m through it.
// With the root 1e-8 m deep the foot touches down again and the run completes.
TEST_F(CyclicCli, CampaignRun57KeepsTheFootOnTheGround) {
  const auto r = leg_sim("campaign" + leg() + " --runs 200 --jumps 5 --seed 1 --only-run 57 --json " + dir_ + "/a.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto run = read_json("a.json")["runs"][0];
  EXPECT_EQ(run["run"].get<int>(), 57);
  EXPECT_FALSE(run["fell"].get<bool>());
  EXPECT_EQ(run["jumps_completed"].get<int>(), 5);
  // 1e-8 m (the root's depth) plus the integrator's 1e-10 on positions.
  EXPECT_LT(run["max_tip_depth_in_flight_m"].get<double>(), 1.1e-8);
}

// The joints' ratings hold on perturbed legs: no end stop, no log row above the leg
// config's rated speed (the executive's speed guard and soft stops; the thrust table
// plans the knee up to 0.96 of the rating and a lagging leg used to catch up at 22 rad/s).
// Every run completes its jumps and there are no false detections.
TEST_F(CyclicCli, SmallCampaignStaysWithinTheJointRatings) {
  ASSERT_EQ(leg_sim("campaign" + leg() + " --runs 3 --jumps 2 --seed 11 --json " + dir_ + "/a.json").exit_code, 0);
  const auto all = read_json("a.json")["all"];
  EXPECT_EQ(all["limit_violations"].get<int>(), 0);
  EXPECT_EQ(all["falls"].get<int>(), 0);
  EXPECT_EQ(all["faults"].get<int>(), 0);
  EXPECT_EQ(all["simulator_failures"].get<int>(), 0);
  EXPECT_EQ(all["jumps_completed"].get<int>(), all["jumps_target"].get<int>());
  EXPECT_EQ(all["false_detections"].get<int>(), 0);
}

// All or nothing: a failed plot (a matplotlib on PYTHONPATH whose import raises) leaves
// no --json, --csv or --log-dir file (the logs used to be renamed in before the plot),
// and says so in one line naming the plot.
TEST_F(CyclicCli, AFailedPlotWritesNoOutputAndNoLog) {
  fs::create_directories(dir_ + "/fake/matplotlib");
  std::ofstream(dir_ + "/fake/matplotlib/__init__.py") << "raise ImportError('fake matplotlib for the test')\n";
  fs::create_directories(dir_ + "/logs");
  const auto r = testing::run_tool("PYTHONPATH=" + dir_ + "/fake " + LEG_SIM_EXE + " cyclic" + leg() +
                                   " --jumps 1 --landing baseline --json " + dir_ + "/c.json --csv " + dir_ + "/c.csv --plot " +
                                   dir_ + "/c.png --log-dir " + dir_ + "/logs");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("leg_sim: error: --plot " + dir_ + "/c.png: plot script plot_cyclic.py failed"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("ImportError: fake matplotlib for the test; nothing written\n"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("Traceback"), std::string::npos) << r.output;
  EXPECT_EQ(files(), 2u) << "only fake/ and logs/";
  EXPECT_TRUE(fs::is_empty(dir_ + "/logs"));
}

// An interrupted run leaves nothing: SIGTERM while the jumps are simulated (its --json
// and --csv temporaries exist from the start) ends leg_sim by that signal (exit status
// 128 + 15 in the shell) with no *.partial.PID file and no output in the directory.
TEST_F(CyclicCli, SigtermMidRunLeavesNoPartialFiles) {
  const std::string out = dir_ + "/out";
  fs::create_directory(out);
  const auto r = testing::run_tool("sh -c '" + std::string(LEG_SIM_EXE) + " cyclic" + leg() + " --jumps 15 --quiet --json " +
                                   out + "/c.json --csv " + out + "/c.csv & pid=$!; "
                                   "while ! ls " + out + "/.c.csv.partial.* >/dev/null 2>&1; do sleep 0.05; done; "
                                   "sleep 0.3; kill -TERM $pid; wait $pid; echo status $?'");
  EXPECT_NE(r.output.find("status 143"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_empty(out)) << (fs::is_empty(out) ? "" : fs::directory_iterator(out)->path().string());
}

// An output that cannot be created (here in /proc, which passes access(W_OK) for root)
// is refused before any jump is simulated: the run summary, printed after the runs,
// never appears. Also for campaign --only-run --log-dir's logs.
TEST_F(CyclicCli, AnUncreatableOutputIsFoundBeforeSimulating) {
  for (const std::string& out : {std::string(" --json /proc/springbok_c.json"), std::string(" --csv /proc/springbok_c.csv"),
                                 std::string(" --plot /proc/springbok_c.png"), std::string(" --log-dir /proc")}) {
    const auto r = leg_sim("cyclic" + leg() + " --jumps 15 --compare" + out);
    EXPECT_EQ(r.exit_code, 2) << out << ": " << r.output;
    EXPECT_EQ(r.output.find("leg_sim cyclic: 15 jumps"), std::string::npos) << out << ": refused after simulating: " << r.output;
  }
  const auto c = leg_sim("campaign" + leg() + " --runs 4 --jumps 5 --only-run 1 --log-dir /proc");
  EXPECT_EQ(c.exit_code, 2) << c.output;
  EXPECT_NE(c.output.find("--log-dir"), std::string::npos) << c.output;
  EXPECT_EQ(c.output.find("leg_sim campaign: 4 runs"), std::string::npos) << "refused before the runs: " << c.output;
}

// Progress lines go to stderr only (the first and the last completed jump, at most one
// a second between; every 10 campaign runs and the last) and --quiet silences them;
// stdout keeps just the results.
TEST_F(CyclicCli, ProgressGoesToStderrUnlessQuiet) {
  const std::string cyclic = std::string(LEG_SIM_EXE) + " cyclic" + leg() + " --jumps 2 --landing baseline";
  const auto out = testing::run_tool("(" + cyclic + " 2>/dev/null)");
  const auto err = testing::run_tool("(" + cyclic + " 2>&1 1>/dev/null)");
  const auto quiet = testing::run_tool("(" + cyclic + " --quiet 2>&1 1>/dev/null)");
  EXPECT_EQ(out.exit_code, 0) << out.output;
  EXPECT_NE(out.output.find("baseline   jumps  2/2"), std::string::npos) << out.output;
  EXPECT_EQ(out.output.find("elapsed"), std::string::npos) << "no progress on stdout: " << out.output;
  EXPECT_NE(err.output.find("leg_sim cyclic: 1/2 jumps, "), std::string::npos) << err.output;
  EXPECT_NE(err.output.find("leg_sim cyclic: 2/2 jumps, "), std::string::npos) << err.output;
  EXPECT_EQ(quiet.output, "") << quiet.output;
  const std::string campaign = std::string(LEG_SIM_EXE) + " campaign" + leg() + " --runs 11 --jumps 1";
  const auto runs = testing::run_tool("(" + campaign + " 2>&1 1>/dev/null)");
  EXPECT_EQ(runs.exit_code, 0) << runs.output;
  EXPECT_NE(runs.output.find("leg_sim campaign: 10/11 runs, "), std::string::npos) << runs.output;
  EXPECT_NE(runs.output.find("leg_sim campaign: 11/11 runs, "), std::string::npos) << runs.output;
  EXPECT_EQ(runs.output.find("campaign: 1/11 runs"), std::string::npos) << "every 10 runs and the last: " << runs.output;
  EXPECT_EQ(testing::run_tool("(" + campaign + " --quiet 2>&1 1>/dev/null)").output, "");
}

// The executive's foot-hop counters (fsm::Outputs::foot_hops, foot_placement_timeouts)
// are columns of the executive log (--log-dir) and fields of the campaign's runs and
// totals. The baseline landing puts the tip off the stance tip x, so every landing is
// followed by a hop (docs/cyclic.md: 15 in 15 jumps): the counters are not all zero.
TEST_F(CyclicCli, FootHopCountersAreInTheExecutiveLogAndTheCampaign) {
  ASSERT_EQ(leg_sim("cyclic" + leg() + " --jumps 2 --landing baseline --json " + dir_ + "/c.json --log-dir " + dir_).exit_code, 0);
  const auto summary = read_json("c.json")["baseline"];
  const long hops = summary["foot_hops"].get<long>(), timeouts = summary["foot_placement_timeouts"].get<long>();
  EXPECT_GE(hops, 2) << "one hop after each of the 2 baseline landings";
  // Read back by column name: the counters start at 0 and the last row holds the summary's.
  std::ifstream log(dir_ + "/cyclic_baseline_executive.csv");
  auto fields = [](const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
    return out;
  };
  std::string line;
  ASSERT_TRUE(std::getline(log, line));
  const std::vector<std::string> header = fields(line);
  auto column = [&](const std::vector<std::string>& row, const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return it == header.end() ? -1L : std::stol(row.at(static_cast<std::size_t>(it - header.begin())));
  };
  std::vector<std::string> first, last;
  while (std::getline(log, line)) (first.empty() ? first : last) = fields(line);
  ASSERT_FALSE(last.empty());
  EXPECT_EQ(column(first, "foot_hops"), 0);
  EXPECT_EQ(column(last, "foot_hops"), hops);
  EXPECT_EQ(column(last, "foot_placement_timeouts"), timeouts);

  const auto r = leg_sim("campaign" + leg() + " --runs 2 --jumps 2 --seed 11 --landing baseline --json " + dir_ + "/a.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("hops/tmo"), std::string::npos) << r.output;
  const auto a = read_json("a.json");
  long run_hops = 0, run_timeouts = 0;
  for (const auto& run : a["runs"]) {
    run_hops += run["foot_hops"].get<long>();
    run_timeouts += run["foot_placement_timeouts"].get<long>();
  }
  EXPECT_GE(run_hops, 2) << "a hop after the baseline landings of each run";
  EXPECT_EQ(a["all"]["foot_hops"].get<long>(), run_hops);
  EXPECT_EQ(a["all"]["foot_placement_timeouts"].get<long>(), run_timeouts);
  EXPECT_EQ(a["ground_higher"]["foot_hops"].get<long>() + a["ground_lower"]["foot_hops"].get<long>(), run_hops);
}

// The friction calibration: an excitation log from a leg whose friction is not the
// config's (x1.2 / x0.8), fitted with the config as the model: the fit must find the
// simulator's true values within 5 % (the bound) with the sensor noise on.
TEST_F(CyclicCli, CalibrationRecoversTheSimulatorsFriction) {
  std::ifstream in(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string yaml = ss.str();
  const std::pair<const char*, const char*> swaps[] = {{"static_friction_nm: 3.24", "static_friction_nm: 3.888"},
                                                       {"viscous_friction_nm_s_per_rad: 1.45", "viscous_friction_nm_s_per_rad: 1.16"},
                                                       {"static_friction_nm: 10.72", "static_friction_nm: 8.576"},
                                                       {"viscous_friction_nm_s_per_rad: 1.77", "viscous_friction_nm_s_per_rad: 2.124"}};
  for (const auto& [from, to] : swaps) {
    const auto at = yaml.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    yaml.replace(at, std::string(from).size(), to);
  }
  std::ofstream(dir_ + "/true_leg.yaml") << yaml;
  auto r = leg_sim("excite --config " + dir_ + "/true_leg.yaml --out " + dir_ + "/ex.csv --duration 20");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = testing::run_tool(std::string(OFFLINE_OPT_EXE) + " calibrate-friction" + leg() + " --log " + dir_ +
                        "/ex.csv --json " + dir_ + "/fit.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json("fit.json");
  const double truth[2][2] = {{3.888, 1.16}, {8.576, 2.124}};
  const char* names[2] = {"hip", "knee"};
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE(names[k]);
    EXPECT_NEAR(j[names[k]]["static_friction_nm"].get<double>(), truth[k][0], 0.05 * truth[k][0]);
    EXPECT_NEAR(j[names[k]]["viscous_friction_nm_s_per_rad"].get<double>(), truth[k][1], 0.05 * truth[k][1]);
  }
}

struct Bad {
  std::string args;
  const char* expect;  ///< part of the message: the flag and what is allowed
};

TEST_F(CyclicCli, BadInputIsRefusedWithExit2AndNoOutput) {
  const std::string out = " --json " + dir_ + "/o.json";
  const Bad cases[] = {
      {"cyclic" + leg() + " --jumps 0" + out, "--jumps"},
      {"cyclic" + leg() + " --jumps 2.5" + out, "whole number"},
      {"cyclic" + leg() + " --jumps many" + out, "--jumps"},
      {"cyclic" + leg() + " --landing hard" + out, "--landing"},
      {"cyclic" + leg() + " --compare --landing baseline" + out, "--compare"},
      {"cyclic" + leg() + " --table no_such_table" + out, "no thrust table named 'no_such_table'"},
      {"cyclic" + leg() + " --log-dir /nonexistent/dir" + out, "--log-dir"},
      {"cyclic" + leg() + " --executive-config /nonexistent/e.yaml" + out, "--executive-config"},
      {"cyclic --config /nonexistent/leg.yaml" + out, "--config"},
      {"campaign" + leg() + " --runs 0" + out, "--runs"},
      {"campaign" + leg() + " --runs 1 --jumps 0" + out, "--jumps"},
      {"campaign" + leg() + " --runs 1 --landing fast" + out, "--landing"},
      {"excite" + leg() + " --duration 1 --out " + dir_ + "/ex.csv", "[5, 600]"},
      {"excite" + leg() + " --out /nonexistent/dir/ex.csv", "--out"},
  };
  for (const Bad& c : cases) {
    const auto r = leg_sim(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(files(), 0u) << c.args << ": partial output";
  }
  // calibrate-friction: a missing log, a log with a bad number (named by line and
  // column), a log too short to fit.
  const std::string cal = std::string(OFFLINE_OPT_EXE) + " calibrate-friction" + leg();
  auto r = testing::run_tool(cal + " --log /nonexistent/ex.csv");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--log"), std::string::npos) << r.output;
  std::ofstream(dir_ + "/bad.csv") << "time_s,q_hip_rad,q_knee_rad,iq_hip_a,iq_knee_a\n0,0,0,0,0\n0.001,0,zero,0,0\n";
  r = testing::run_tool(cal + " --log " + dir_ + "/bad.csv");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.csv:3:3"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("q_knee_rad"), std::string::npos) << r.output;
  std::ofstream(dir_ + "/short.csv") << "time_s,q_hip_rad,q_knee_rad,iq_hip_a,iq_knee_a\n0,0,0,0,0\n0.001,0,0,0,0\n";
  r = testing::run_tool(cal + " --log " + dir_ + "/short.csv");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("samples"), std::string::npos) << r.output;
  std::ofstream(dir_ + "/nohead.csv") << "t,q1,q2\n0,0,0\n";
  r = testing::run_tool(cal + " --log " + dir_ + "/nohead.csv");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("time_s"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace springbok
