// The take-off command line on a small instance (tests/offline_opt/takeoff_ci.yaml:
// 20 + 14 coarse intervals, a 5 ms refined grid): the compiled table is regenerated
// byte for byte (re-sampled and refined), the family of jumps reaches exactly the requested apex with less
// energy than the highest jump, an unreachable apex is reported infeasible with no
// table written, a problem file with an unknown key is refused naming it; and the KKT
// conditions hold at Ipopt's coarse optimum.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_tool.hpp"
#include "test_leg.hpp"
#include "springbok/offline_opt/table_writer.hpp"
#include "springbok/offline_opt/takeoff_analysis.hpp"

namespace springbok::offline_opt {
namespace {

namespace fs = std::filesystem;

const std::string kCiProblem = SPRINGBOK_SOURCE_DIR "/tests/offline_opt/takeoff_ci.yaml";

std::string read_all(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

fs::path fresh_dir(const std::string& name) {
  // Per process: two test runs at once (two build trees) must not share a directory.
  const fs::path d = fs::temp_directory_path() / ("springbok_takeoff_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Where and with which commit a --table in `extra` is written (refused without --table).
std::string table_flags(const fs::path& dir, const std::string& extra) {
  return extra.find("--table ") == std::string::npos ? "" : " --table-dir " + dir.string() + " --commit test";
}

// One run of `offline_opt takeoff` on the small problem into `dir`, --no-refine: the
// summary of the re-sampled coarse optimum (a table from it is refused: its stretched
// stance leaves interval defects above kMaxTableViolation).
testing::ToolResult run_takeoff(const fs::path& dir, const std::string& extra, const std::string& problem = kCiProblem) {
  return testing::run_tool(std::string(OFFLINE_OPT_BINARY) + " takeoff --config " SPRINGBOK_CONFIG_DIR
                           "/awesome_leg.yaml --problem " + problem + " --out " + dir.string() + " --json " +
                           (dir / "s.json").string() + " --solver ipopt --quiet" + table_flags(dir, extra) +
                           " --no-refine " + extra);
}

// The same with the refined re-solve on the 5 ms grid (stance step fixed, flight step
// free within kRefinedFlightStepRange), by `solvers` ("--solver X --refine-solver Y").
testing::ToolResult run_takeoff_refined(const fs::path& dir, const std::string& extra,
                                        const std::string& solvers = "--solver ipopt --refine-solver ipopt") {
  return testing::run_tool(std::string(OFFLINE_OPT_BINARY) + " takeoff --config " SPRINGBOK_CONFIG_DIR
                           "/awesome_leg.yaml --problem " + kCiProblem + " --out " + dir.string() + " --json " +
                           (dir / "s.json").string() + " " + solvers + " --quiet" + table_flags(dir, extra) + " " +
                           extra);
}

nlohmann::json summary(const fs::path& dir) { return nlohmann::json::parse(read_all(dir / "s.json")); }

// The highest jump of the small problem, coarse and refined by our SQP (the refined 5 ms
// re-solve converges once the flight step is free: tests/sqp/takeoff_refined_test.cpp),
// written twice: the same bytes.
TEST(TakeoffTables, RegeneratingGivesByteIdenticalFiles) {
  const fs::path a = fresh_dir("det_a"), b = fresh_dir("det_b");
  const std::string ours = "--solver sqp --refine-solver sqp";
  const auto ra = run_takeoff_refined(a, "--table ci", ours);
  ASSERT_EQ(ra.exit_code, 0) << ra.output;
  const auto rb = run_takeoff_refined(b, "--table ci", ours);
  ASSERT_EQ(rb.exit_code, 0) << rb.output;
  const std::string ta = read_all(a / "thrust_ci.cpp");
  EXPECT_GT(ta.size(), 1000u);
  EXPECT_EQ(ta, read_all(b / "thrust_ci.cpp"));
  EXPECT_EQ(read_all(a / "index.cpp"), read_all(b / "index.cpp"));
  EXPECT_NE(read_all(a / "index.cpp").find("&thrust_ci"), std::string::npos);
}

// The refined tables' determinism in CI time: a family jump of the small problem,
// coarse and refined by Ipopt, written twice: the same bytes (the refined solve is
// warm-started from the coarse one, primal and dual, so the whole chain is checked).
TEST(TakeoffTables, RefinedRegenerationGivesByteIdenticalFiles) {
  const fs::path a = fresh_dir("refined_a"), b = fresh_dir("refined_b");
  const auto ra = run_takeoff_refined(a, "--apex-tip-height 0.2 --table ci_refined");
  ASSERT_EQ(ra.exit_code, 0) << ra.output;
  const auto rb = run_takeoff_refined(b, "--apex-tip-height 0.2 --table ci_refined");
  ASSERT_EQ(rb.exit_code, 0) << rb.output;
  EXPECT_EQ(summary(a)["refined_status"], "Ipopt: optimal solution found");
  EXPECT_GT(summary(a)["iterations"]["refined"].get<int>(), 0);
  const std::string ta = read_all(a / "thrust_ci_refined.cpp");
  EXPECT_GT(ta.size(), 1000u);
  EXPECT_EQ(ta, read_all(b / "thrust_ci_refined.cpp"));
}

TEST(TakeoffFamily, ReachesExactlyTheRequestedApexWithLessEnergyThanTheHighestJump) {
  const fs::path top = fresh_dir("top"), low = fresh_dir("low");
  const auto rt = run_takeoff(top, "");
  ASSERT_EQ(rt.exit_code, 0) << rt.output;
  const double max_apex = summary(top)["apex_tip_height_m"];
  const double target = 0.5 * max_apex;
  const auto rl = run_takeoff(low, "--apex-tip-height " + std::to_string(target));
  ASSERT_EQ(rl.exit_code, 0) << rl.output;
  const auto s = summary(low);
  // An equality at the last node of both problems, met to the solver's tolerance (Ipopt's
  // unscaled constr_viol_tol is set to that tolerance; the row is in metres).
  EXPECT_NEAR(s["apex_tip_height_m"].get<double>(), std::stod(std::to_string(target)),
              load_takeoff_settings(kCiProblem).tolerance);
  EXPECT_LT(s["battery_energy_drawn_j"].get<double>(), summary(top)["battery_energy_drawn_j"].get<double>());
}

TEST(TakeoffCli, AnUnreachableApexIsInfeasibleAndWritesNoTable) {
  const fs::path d = fresh_dir("infeasible");
  const auto r = run_takeoff(d, "--apex-tip-height 2.0 --table too_high");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("infeasible"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "thrust_too_high.cpp"));
  EXPECT_FALSE(fs::exists(d / "index.cpp"));
}

// The re-sampled coarse optimum (--no-refine) meets its rows only at the coarse nodes:
// the table writer refuses it, naming the violation, and writes nothing.
TEST(TakeoffCli, ATableAboveTheViolationLimitIsRefusedAndNothingIsWritten) {
  const fs::path d = fresh_dir("refused");
  const auto r = run_takeoff(d, "--table refused");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("refused, the solution violates"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "thrust_refused.cpp"));
  EXPECT_FALSE(fs::exists(d / "index.cpp"));
  EXPECT_FALSE(fs::exists(d / "s.json"));
}

TEST(TakeoffCli, AProblemFileWithAnUnknownKeyIsRefusedNamingIt) {
  const fs::path d = fresh_dir("badkey");
  const fs::path bad = d / "bad.yaml";
  {
    std::ofstream f(bad);
    f << read_all(kCiProblem) << "\nextra_knob: 1\n";
  }
  const auto r = run_takeoff(d, "", bad.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("extra_knob"), std::string::npos) << r.output;
}

// A stance tip x the leg cannot reach is refused before any solve, naming key and file
// (the landing's check: one function for both problems).
TEST(TakeoffCli, AnUnreachableStanceTipXExitsTwoNamingIt) {
  const fs::path d = fresh_dir("far_tip");
  const fs::path far = d / "far.yaml";
  std::string text = read_all(kCiProblem);
  const std::string key = "tip_x_from_hip_m: 0.0";
  ASSERT_NE(text.find(key), std::string::npos);
  text.replace(text.find(key), key.size(), "tip_x_from_hip_m: 0.9");
  {
    std::ofstream f(far);
    f << text;
  }
  const auto r = run_takeoff(d, "", far.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("stance.tip_x_from_hip_m 0.9"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(far.string()), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("iter"), std::string::npos) << "refused before solving: " << r.output;
}

// An initial guess outside the joints' limits is refused before solving, naming the key
// (pose_rad [10, 1.8] used to end in "coarse take-off problem not solved: infeasible").
TEST(TakeoffCli, AnInitialPoseOutsideTheJointLimitsExitsTwoNamingIt) {
  const fs::path d = fresh_dir("bad_pose");
  const fs::path bad = d / "bad.yaml";
  std::string text = read_all(kCiProblem);
  const std::string key = "pose_rad: [0.6, 1.2]";
  ASSERT_NE(text.find(key), std::string::npos);
  text.replace(text.find(key), key.size(), "pose_rad: [10.0, 1.8]");
  {
    std::ofstream f(bad);
    f << text;
  }
  const auto r = run_takeoff(d, "", bad.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("initial_guess.pose_rad [10.0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("position limits"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("iter"), std::string::npos) << "refused before solving: " << r.output;
}

// Limits past which the problem's own bounds cross (a margin over half the joint range,
// a joint height above the shank, a normal-force floor above the weight) and a refined
// step beyond the horizon are refused at load, exit 2 naming file:line, the key and the
// allowed range, before any solve. They used to crash the solver's restoration phase
// (exit 139) or, for the step, loop in the take-off analysis for minutes.
TEST(TakeoffCli, LimitsThatCrossTheProblemsBoundsExitTwoNamingTheKeyBeforeSolving) {
  const fs::path d = fresh_dir("crossed_limits");
  const std::string text = read_all(kCiProblem);
  struct Case {
    std::string shipped, bad, message;
  };
  for (const Case& c : {Case{"position_margin_rad: 0.04", "position_margin_rad: 2.5",
                             ":11:24: limits.position_margin_rad: expected a number in [0, 2.4)"},
                        Case{"position_margin_rad: 0.04", "position_margin_rad: 1e308", "limits.position_margin_rad"},
                        Case{"min_joint_height_m: 0.02", "min_joint_height_m: 1e308",
                             "limits.min_joint_height_m: expected a number in [0, 0.451) (the shank length)"},
                        Case{"min_normal_force_n: 30.0", "min_normal_force_n: 1e200",
                             "limits.min_normal_force_n: expected a number in [0, 118.328) (the leg's weight)"},
                        Case{"refined_time_step_s: 0.005", "refined_time_step_s: 1e308",
                             "grid.refined_time_step_s: expected a step in [5.1e-05, 0.03] s"}}) {
    std::string t = text;
    ASSERT_NE(t.find(c.shipped), std::string::npos) << c.shipped;
    t.replace(t.find(c.shipped), c.shipped.size(), c.bad);
    const fs::path bad = d / "bad.yaml";
    std::ofstream(bad) << t;
    const auto r = run_takeoff(d, "", bad.string());
    EXPECT_EQ(r.exit_code, 2) << c.bad << ": " << r.output;
    EXPECT_NE(r.output.find(bad.string()), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << r.output;
  }
}

// Weights and gains that were accepted and then ended in "not solved" without a key are
// refused at load naming theirs (a weight of 1e308 overflows the cost).
TEST(TakeoffSettingsRanges, ValuesThatCouldOnlyFailTheSolveAreRefusedNamingTheirKey) {
  const std::string text = read_all(kCiProblem);
  struct Case {
    std::string shipped, bad, key;
  };
  for (const Case& c : {Case{"force: 1.0e-8", "force: 1.0e308", "weights.force"},
                        Case{"jerk: 1.0e-10", "jerk: 1.0e308", "weights.jerk"},
                        Case{"kp_nm_per_rad: [3000.0, 3000.0]", "kp_nm_per_rad: [3000.0, 1e308]",
                             "tracking.kp_nm_per_rad"},
                        Case{"speed_limit_rad_per_s: 19.285", "speed_limit_rad_per_s: 1e308",
                             "limits.speed_limit_rad_per_s"},
                        Case{"time_step_bounds_s: [0.002, 0.03]", "time_step_bounds_s: [0.002, 1e308]",
                             "grid.time_step_bounds_s"}}) {
    std::string t = text;
    ASSERT_NE(t.find(c.shipped), std::string::npos) << c.shipped;
    t.replace(t.find(c.shipped), c.shipped.size(), c.bad);
    try {
      model::read_strict(model::StrictDocument::from_string(t, "takeoff.yaml"),
                         [](const model::StrictNode& r) { return read_takeoff_settings(r); });
      ADD_FAILURE() << c.bad << " accepted";
    } catch (const model::ConfigError& e) {
      EXPECT_EQ(e.key_path(), c.key) << e.what();
      EXPECT_GT(e.line(), 0) << e.what();
    }
  }
}

// All or nothing: when the plot fails (a matplotlib on PYTHONPATH whose import raises)
// none of the node CSVs, the PNG or the JSON appears (the CSVs used to be renamed in
// before the plot), and the error is one line naming the plot, not a traceback.
TEST(TakeoffCli, AFailedPlotWritesNoOutput) {
  const fs::path d = fresh_dir("failed_plot");
  fs::create_directories(d / "fake" / "matplotlib");
  std::ofstream(d / "fake" / "matplotlib" / "__init__.py") << "raise ImportError('fake matplotlib for the test')\n";
  const auto r = testing::run_tool("PYTHONPATH=" + (d / "fake").string() + " " + OFFLINE_OPT_BINARY + " takeoff --config "
                                   SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml --problem " + kCiProblem + " --out " + d.string() +
                                   " --json " + (d / "s.json").string() + " --solver ipopt --quiet --no-refine");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("offline_opt: error: --out " + (d / "").string() + "takeoff.png: plot script plot_takeoff.py failed"),
            std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ImportError: fake matplotlib for the test; nothing written\n"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("Traceback"), std::string::npos) << r.output;
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(d)) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "fake") << e.path();
  }
  EXPECT_EQ(entries, 1u);
}

// --commit and --table-dir only say how the table is written: without --table they are
// refused before solving (they used to be ignored silently).
TEST(TakeoffCli, CommitAndTableDirWithoutATableAreRefused) {
  const fs::path d = fresh_dir("no_table");
  for (const std::string& extra : {std::string(" --commit abc"), " --table-dir " + d.string()}) {
    const auto r = testing::run_tool(std::string(OFFLINE_OPT_BINARY) + " takeoff --config " SPRINGBOK_CONFIG_DIR
                                     "/awesome_leg.yaml --problem " + kCiProblem + " --out " + d.string() + " --json " +
                                     (d / "s.json").string() + " --quiet" + extra);
    EXPECT_EQ(r.exit_code, 2) << extra << ": " << r.output;
    EXPECT_NE(r.output.find(extra.substr(1, extra.find(' ', 1) - 1) + ": only with --table NAME"), std::string::npos) << r.output;
    EXPECT_TRUE(fs::is_empty(d)) << "nothing written";
  }
}

// The foot placement (config `stance.tip_x_from_hip_m`): the start pose puts the tip at
// the configured x relative to the hip, and the stance keeps it there (the tip is still).
// Asked 3 cm ahead of the hip on the small problem, the re-sampled table's first sample
// is there: an equality at node 0 of both problems, met to the solver's tolerance (m;
// Ipopt's unscaled constr_viol_tol is that tolerance); the stance tip offset is the
// transcription's (tip velocity held at every node), well under a millimetre.
TEST(TakeoffCli, TheStartPoseHoldsTheTipAtTheConfiguredStanceTipX) {
  const fs::path d = fresh_dir("tip_x");
  const fs::path moved = d / "moved.yaml";
  std::string text = read_all(kCiProblem);
  const std::string key = "tip_x_from_hip_m: 0.0";
  ASSERT_NE(text.find(key), std::string::npos);
  text.replace(text.find(key), key.size(), "tip_x_from_hip_m: 0.03");
  {
    std::ofstream f(moved);
    f << text;
  }
  const auto r = run_takeoff(d, "", moved.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = summary(d);
  const TakeoffSettings settings = load_takeoff_settings(moved.string());
  EXPECT_NEAR(s["stance_tip_x_from_hip_m"].get<double>(), 0.03, settings.tolerance);
  EXPECT_LE(s["max_stance_tip_offset_m"].get<double>(), 1e-3);
  EXPECT_DOUBLE_EQ(settings.stance_tip_x_from_hip_m, 0.03);
  const TakeoffSettings shipped = load_takeoff_settings(kCiProblem);
  EXPECT_NE(takeoff_settings_hash(settings), takeoff_settings_hash(shipped));  // in the tables' problem hash
}

// Ipopt's answer satisfies the KKT conditions of our NLP, evaluated by our own
// functions: stationarity grad f + J' lambda + z = 0 (Ipopt's signs) and primal
// feasibility. Ipopt's "optimal" means a KKT error of 1e-6 on its internally scaled
// problem (gradient-based row scaling, multipliers divided by up to |lambda| / 100)
// and, unscaled, dual infeasibility <= dual_inf_tol = 1 and constraint violation <=
// constr_viol_tol (our adapter sets it to the tolerance, 1e-6). Those two unscaled
// criteria are what is asserted here, on the variables that are not fixed.
TEST(TakeoffCoarse, IpoptOptimumSatisfiesKkt) {
  const model::Model m = testing::shipped_leg();
  const TakeoffSettings s = load_takeoff_settings(kCiProblem);
  TakeoffOcp ocp(m, s, s.stance_intervals, s.flight_intervals);
  const TakeoffSolveReport r = solve_takeoff_problem(ocp, SolverChoice::kIpopt, s, nullptr);
  ASSERT_TRUE(r.converged) << r.status;
  sqp::OcpAsNlp nlp(ocp);
  const int n = nlp.num_variables(), mc = nlp.num_constraints();
  Eigen::VectorXd grad(n), g(mc), x_lo(n), x_hi(n), g_lo(mc), g_hi(mc);
  ASSERT_TRUE(nlp.gradient(r.z, grad));
  ASSERT_TRUE(nlp.constraints(r.z, g));
  nlp.bounds(x_lo, x_hi, g_lo, g_hi);
  std::vector<int> rows, cols;
  nlp.jacobian_structure(rows, cols);
  Eigen::VectorXd values(rows.size());
  ASSERT_TRUE(nlp.jacobian(r.z, values));
  Eigen::VectorXd stationarity = grad + r.bound_multipliers;
  for (std::size_t k = 0; k < rows.size(); ++k) stationarity[cols[k]] += values[k] * r.lambda[rows[k]];
  // A variable fixed by equal bounds (the start at rest, the flight's zero force) is a
  // parameter to Ipopt (fixed_variable_treatment make_parameter), which returns no
  // multiplier for it; that multiplier is free in sign, so its stationarity row holds
  // with z_i = -(grad f + J' lambda)_i whatever the value. (The node-0 base velocity's
  // row reads 1.97 with the stance tip x held: the start-at-rest bound's reaction.)
  int fixed = 0;
  for (int i = 0; i < n; ++i)
    if (x_lo[i] == x_hi[i]) stationarity[i] = 0.0, ++fixed;
  EXPECT_GT(fixed, 0);
  EXPECT_LE(stationarity.cwiseAbs().maxCoeff(), 1.0);
  for (int i = 0; i < mc; ++i) {
    EXPECT_GE(g[i], g_lo[i] - s.tolerance) << "row " << i;
    EXPECT_LE(g[i], g_hi[i] + s.tolerance) << "row " << i;
  }
  const TakeoffAnalysis a = analyse_takeoff(m, ocp, r);
  // The current limit is what stops the jump: active at take-off, as in the paper's Fig. 9.
  EXPECT_GE(a.peak_iq_a, 49.95);
  EXPECT_LE(a.peak_iq_a, 50.0 + 1e-3);
}

}  // namespace
}  // namespace springbok::offline_opt
