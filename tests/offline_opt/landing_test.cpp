// The landing problem (problem 40): stage derivatives against finite differences, the
// impact constraint against model/'s sticking map, the settings' refusals, and the
// CLI's bad-input exits. Long solves live in `offline_opt landing`, not here.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <tuple>

#include <gtest/gtest.h>

#include "run_tool.hpp"
#include "springbok/model/config_hash.hpp"
#include "springbok/model/impact.hpp"
#include "springbok/offline_opt/landing.hpp"
#include "springbok/solver_ipopt/ipopt_adapter.hpp"
#include "springbok/solver/sqp.hpp"
#include "springbok/trajectories/landing_table.hpp"
#include "ocp_stage_check.hpp"
#include "test_leg.hpp"

namespace springbok::offline_opt {
namespace {

LandingSettings settings() { return load_landing_settings(SPRINGBOK_CONFIG_DIR "/landing.yaml"); }
model::Model sim_leg() { return testing::shipped_leg(/*rotor_inertia_in_mass_matrix=*/true); }

// Central differences with h = 1e-6 on the solver's O(1) scaled variables: truncation
// ~h^2 |f'''| and rounding ~1e-16 |f| / h give ~1e-8 absolute on entries up to ~1e2, so
// 1e-6 relative to the largest entry separates a right derivative from a wrong one.
constexpr double kStep = 1e-6;
constexpr double kRelTol = 1e-6;

TEST(LandingOcp, DerivativesMatchFiniteDifferences) {
  const model::Model m = sim_leg();
  LandingSettings s = settings();
  s.intervals = 6;
  LandingOcp ocp(m, s, 2.7);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  for (int stage : {0, 2, 6}) {  // the impact node, a braking node, the last node
    const auto dim = ocp.dimensions(stage);
    const int nx = dim.states, np = kLandingNp;
    Eigen::VectorXd x(nx), u(0), p(np);
    ocp.initial_guess(stage, x, u);
    ocp.initial_parameters(p);
    for (int i = 0; i < nx; ++i) x[i] += jitter(rng);
    for (int i = 0; i < np; ++i) p[i] += jitter(rng);
    x[4] = 0.3, x[5] = -0.02;  // 1.5 rad/s and -0.1 rad/s: friction's tanh on its slope and near its plateau
    testing::expect_stage_derivatives_match_differences(ocp, stage, x, u, p, rng, kStep, kRelTol);
  }
}

// Node 0's impact rows are zero exactly on model/'s sticking map (the rollout's start):
// the constraint and the map are the same law. 1e-12: both are a 3x3 solve of O(1) data.
TEST(LandingOcp, ImpactRowsVanishOnTheStickingMap) {
  const model::Model m = sim_leg();
  const LandingSettings s = settings();
  const LandingGains g{{1.1, 0.9}, {50, 50}, {5, 5}};
  const auto xs = landing_rollout(m, s, 2.7, g);
  Eigen::Matrix<double, kLandingNw, 1> w;
  w << xs[0], 1.1, 0.9, 50, 50, 5, 5;
  const auto nq = landing_node_quantities<double>(m, s, 2.7, w);
  for (int r : {kLqLandingHip, kLqLandingKnee, kLqTipHeight, kLqImpactVz, kLqImpactVhip, kLqImpactVknee})
    EXPECT_NEAR(nq[r], 0.0, 1e-12) << "row " << r;
  // The placement row is model/'s tip x relative to the hip (the evaluation reports the same).
  model::Kinematics k;
  model::forward_kinematics<double>(m, xs[0].head<3>(), model::Vec3::Zero(), k);
  EXPECT_EQ(nq[kLqTipX], k.tip.x() - k.hip.x());
  EXPECT_EQ(evaluate_landing(m, s, 2.7, g).touchdown_tip_x_from_hip_m, nq[kLqTipX]);
  const model::ImpactResult imp = model::impact_sticking(m, xs[0].head<3>(), model::Vec3(-2.7, 0, 0));
  EXPECT_NEAR(nq[kLqImpactLoss], imp.energy_lost_j, 1e-9 * imp.energy_lost_j);
  EXPECT_NEAR(nq[kLqImpulseConePlus], imp.impulse_ns.x() - s.design_friction_coefficient * imp.impulse_ns.y(), 1e-10);
  // The tip stays put under the RK4 transition: the stance dynamics hold J a + Jdot v = 0,
  // so the drift is RK4's local error, far below a millimetre over the horizon.
  model::Kinematics k0, kN;
  model::forward_kinematics<double>(m, xs.front().head<3>(), xs.front().tail<3>(), k0);
  model::forward_kinematics<double>(m, xs.back().head<3>(), xs.back().tail<3>(), kN);
  EXPECT_LT((kN.tip - k0.tip).norm(), 1e-4);
}

// The provenance's commit field on a scratch repository: HEAD when clean, HEAD-dirty
// when a file under the watched paths is modified or added (not when one elsewhere is),
// "unknown" outside a repository.
TEST(LandingProvenance, SourceCommitIsHeadOrSaysDirty) {
  if (std::system("git --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "git not installed";
  char tmpl[] = "/tmp/landing_provenance_XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string dir = tmpl;
  auto sh = [&](const std::string& cmd) {
    return std::system(("cd " + dir + " && " + cmd + " > /dev/null 2>&1").c_str());
  };
  EXPECT_EQ(source_commit(dir, {"model"}), "unknown");
  ASSERT_EQ(sh("git init -q . && mkdir model docs && echo a > model/a.txt && echo d > docs/d.txt && git add . && "
               "git -c user.name=t -c user.email=t@t commit -q -m init"),
            0);
  const auto r = testing::run_tool("git -C " + dir + " rev-parse HEAD");
  ASSERT_EQ(r.exit_code, 0);
  const std::string head = r.output.substr(0, 40);
  EXPECT_EQ(source_commit(dir, {"model"}), head);
  ASSERT_EQ(sh("echo changed > docs/d.txt"), 0);
  EXPECT_EQ(source_commit(dir, {"model"}), head) << "a change outside the watched paths";
  ASSERT_EQ(sh("echo b > model/new.txt"), 0);
  EXPECT_EQ(source_commit(dir, {"model"}), head + "-dirty") << "an untracked file";
  ASSERT_EQ(sh("rm model/new.txt && echo changed > model/a.txt"), 0);
  EXPECT_EQ(source_commit(dir, {"docs", "model"}), head + "-dirty") << "a modified file";
  EXPECT_EQ(source_commit(dir + "/model", {"model"}), head + "-dirty") << "paths are from the repository's top";
  std::system(("rm -rf " + dir).c_str());
}

// The shipped table was made from the shipped landing.yaml and leg: a change to either
// without `make landing-table` shows here (the run time refuses another leg itself).
TEST(LandingProvenance, ShippedTableMatchesTheShippedProblem) {
  const trajectories::LandingTable& t = trajectories::landing_table();
  EXPECT_EQ(t.provenance.problem_hash, landing_settings_hash(settings())) << "regenerate with `make landing-table`";
  EXPECT_EQ(t.provenance.leg_config_hash,
            model::leg_config_hash(model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml")));
}

TEST(LandingSettings, BaselineIsTheIssuesHandChosenLanding) {
  const LandingSettings s = settings();
  EXPECT_EQ(s.baseline.q_landing_rad, (std::array<double, 2>{0.6, 0.6}));
  EXPECT_EQ(s.baseline.kp_nm_per_rad, (std::array<double, 2>{300, 300}));
  EXPECT_EQ(s.baseline.kd_nm_s_per_rad, (std::array<double, 2>{10, 10}));
}

std::string shipped_text() {
  std::ifstream f(SPRINGBOK_CONFIG_DIR "/landing.yaml");
  return std::string(std::istreambuf_iterator<char>(f), {});
}

TEST(LandingSettings, RefusesUnknownKeysAndReversedBounds) {
  const std::string text = shipped_text();
  auto load_text = [](const std::string& t) {
    return model::read_strict(model::StrictDocument::from_string(t, "landing.yaml"),
                               [](const model::StrictNode& r) { return read_landing_settings(r); });
  };
  EXPECT_NO_THROW(load_text(text));
  std::string typo = text;
  typo.replace(typo.find("  rest_velocity_si"), 2, "  rest_velocity_sj: 1.0\n  ");
  try {
    load_text(typo);
    ADD_FAILURE() << "unknown key accepted";
  } catch (const model::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("rest_velocity_sj"), std::string::npos) << e.what();
  }
  for (const char* key : {"kp_bounds_nm_per_rad: [0.0, 4000.0]", "kd_bounds_nm_s_per_rad: [0.0, 100.0]"}) {
    std::string rev = text;
    const std::string k = key;
    const std::string name = k.substr(0, k.find(':'));
    rev.replace(rev.find(k), k.size(), name + (name[1] == 'p' ? ": [4000.0, 0.0]" : ": [100.0, 0.0]"));
    try {
      load_text(rev);
      ADD_FAILURE() << "reversed " << name << " accepted";
    } catch (const model::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("reversed"), std::string::npos) << e.what();
    }
  }
}

// Values that were accepted and then ended in "not solved" without a key, or with the
// wrong one, are refused at load naming their own key: an empty gain range, a weight
// that overflows the cost, a table range of 1e308 m/s (reported as the step's).
TEST(LandingSettings, ValuesThatCouldOnlyFailTheSolveAreRefusedNamingTheirKey) {
  const std::string text = shipped_text();
  struct Case {
    std::string shipped, bad, key;
  };
  for (const Case& c : {Case{"kp_bounds_nm_per_rad: [0.0, 4000.0]", "kp_bounds_nm_per_rad: [0.0, 0.0]",
                             "limits.kp_bounds_nm_per_rad"},
                        Case{"kd_bounds_nm_s_per_rad: [0.0, 100.0]", "kd_bounds_nm_s_per_rad: [0.0, 1e308]",
                             "limits.kd_bounds_nm_s_per_rad"},
                        Case{"kp: 1.0e-6", "kp: 1.0e308", "cost.kp"},
                        Case{"terminal_velocity: 1.0", "terminal_velocity: 1.0e308", "cost.terminal_velocity"},
                        Case{"impact_velocity_range_mps: [0.5, 3.5]", "impact_velocity_range_mps: [0.5, 1e308]",
                             "table.impact_velocity_range_mps"},
                        Case{"duration_s: 0.6", "duration_s: 1e308", "horizon.duration_s"}}) {
    std::string t = text;
    ASSERT_NE(t.find(c.shipped), std::string::npos) << c.shipped;
    t.replace(t.find(c.shipped), c.shipped.size(), c.bad);
    try {
      model::read_strict(model::StrictDocument::from_string(t, "landing.yaml"),
                         [](const model::StrictNode& r) { return read_landing_settings(r); });
      ADD_FAILURE() << c.bad << " accepted";
    } catch (const model::ConfigError& e) {
      EXPECT_EQ(e.key_path(), c.key) << e.what();
      EXPECT_GT(e.line(), 0) << e.what();
    }
  }
}

// The foot placement key: required (a landing.yaml without it is refused, naming it) and
// part of the problem's fingerprint (a table made for another tip x is stale).
TEST(LandingSettings, StanceTipXIsRequiredAndInTheHash) {
  const std::string text = shipped_text();
  auto load_text = [](const std::string& t) {
    return model::read_strict(model::StrictDocument::from_string(t, "landing.yaml"),
                               [](const model::StrictNode& r) { return read_landing_settings(r); });
  };
  const LandingSettings shipped = load_text(text);
  EXPECT_EQ(shipped.stance_tip_x_from_hip_m, 0.0) << "the one stance tip x of every stance";
  EXPECT_TRUE(shipped.constrain_stance_tip_x);
  const std::string key = "  tip_x_from_hip_m: 0.0";
  ASSERT_NE(text.find(key), std::string::npos);
  std::string missing = text;
  missing.replace(missing.find(key), key.size(), "  tip_z_from_hip_m: 0.0");
  try {
    load_text(missing);
    ADD_FAILURE() << "landing.yaml without stance.tip_x_from_hip_m accepted";
  } catch (const model::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("tip_x_from_hip_m"), std::string::npos) << e.what();
  }
  std::string moved = text;
  moved.replace(moved.find(key), key.size(), "  tip_x_from_hip_m: 0.01");
  EXPECT_NE(landing_settings_hash(load_text(moved)), landing_settings_hash(shipped));
  LandingSettings free_x = shipped;
  free_x.constrain_stance_tip_x = false;
  EXPECT_NE(landing_settings_hash(free_x), landing_settings_hash(shipped));
}

// A step giving more than kMaxLandingTableEntries entries is refused at load, naming the
// key and the limit: 1e-9 m/s used to overflow the entry count (landing-table segfaulted)
// and 1e-5 m/s asked for 300,001 solves. Over 3.0 m/s the entries are
// floor(3 / step + 1/2) + 1, at most 200 while 3 / step < 199.5, i.e. step > 3 / 199.5
// = 0.0150376 m/s: 0.01503 (199.6 steps, rounded to 200: 201 entries) is refused and
// 0.01504 (199.47 steps: 200 entries) accepted, bracketing the boundary to 1e-5 m/s.
TEST(LandingSettings, ATableStepGivingTooManyEntriesIsRefused) {
  const std::string text = shipped_text();
  auto with_step = [&](const std::string& step) {
    std::string t = text;
    const std::string key = "impact_velocity_step_mps: 0.25";
    t.replace(t.find(key), key.size(), "impact_velocity_step_mps: " + step);
    return model::read_strict(model::StrictDocument::from_string(t, "landing.yaml"),
                               [](const model::StrictNode& r) { return read_landing_settings(r); });
  };
  for (const char* step : {"1.0e-9", "1.0e-5", "0.01503"}) {
    try {
      with_step(step);
      ADD_FAILURE() << "step " << step << " accepted";
    } catch (const model::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("table.impact_velocity_step_mps"), std::string::npos) << what;
      EXPECT_NE(what.find("at most " + std::to_string(kMaxLandingTableEntries)), std::string::npos) << what;
      EXPECT_GT(e.line(), 0) << what;
    }
  }
  const LandingSettings finest = with_step("0.01504");
  EXPECT_EQ(landing_table_entry_count(finest), kMaxLandingTableEntries);
  EXPECT_EQ(landing_table_velocities(finest).size(), static_cast<std::size_t>(kMaxLandingTableEntries));
  // The velocities are the count the load checked, here and past the limit alike.
  LandingSettings past = finest;
  past.table_v_step_mps = 0.01503;
  EXPECT_EQ(landing_table_entry_count(past), kMaxLandingTableEntries + 1);
  EXPECT_THROW(landing_table_velocities(past), std::invalid_argument);
  EXPECT_EQ(landing_table_velocities(settings()).size(), 13u) << "0.5 .. 3.5 m/s by 0.25";
}

TEST(LandingSettings, ImpactVelocityOutsideTheTableIsRefused) {
  const LandingSettings s = settings();
  EXPECT_THROW(check_impact_velocity(s, 0.0), std::invalid_argument);
  EXPECT_THROW(check_impact_velocity(s, -1.0), std::invalid_argument);
  EXPECT_THROW(check_impact_velocity(s, s.table_v_max_mps + 0.01), std::invalid_argument);
  EXPECT_NO_THROW(check_impact_velocity(s, 2.7));
}

std::string tool() { return OFFLINE_OPT_BINARY; }

// Each test writes into its own mkdtemp directory, removed at the end: fixed /tmp names
// collide when two ctest runs go at once.
class LandingCli : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/landing_cli_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string json_flag() const { return " --json " + dir_ + "/out.json"; }
  std::string args() const {
    return " landing --config " SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml --problem " SPRINGBOK_CONFIG_DIR "/landing.yaml" +
           json_flag() + " --quiet";
  }
  std::string dir_;
};

TEST_F(LandingCli, BadImpactVelocityExitsTwoNamingTheValue) {
  for (const char* v : {"0", "-2.7", "4.2"}) {
    const auto r = testing::run_tool(tool() + args() + " --impact-velocity " + v);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("--impact-velocity"), std::string::npos) << r.output;
  }
}

TEST_F(LandingCli, UnknownKeyInTheProblemExitsTwoNamingIt) {
  const std::string path = dir_ + "/bad.yaml";
  {
    std::ofstream f(path);
    f << shipped_text() << "\nextra_knob: 1\n";
  }
  const auto r = testing::run_tool(tool() + " landing --config " SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml --problem " +
                                   path + json_flag() + " --impact-velocity 2.7 --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("extra_knob"), std::string::npos) << r.output;
}

// landing-table with a step too small for the table exits 2 naming the key, before any
// solve, and leaves no partial table behind (it used to segfault, exit 139).
TEST_F(LandingCli, LandingTableRefusesATinyStepBeforeSolving) {
  const std::string path = dir_ + "/tiny_step.yaml";
  {
    std::string t = shipped_text();
    const std::string key = "impact_velocity_step_mps: 0.25";
    t.replace(t.find(key), key.size(), "impact_velocity_step_mps: 1.0e-9");
    std::ofstream f(path);
    f << t;
  }
  const auto r = testing::run_tool(tool() + " landing-table --config " SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml --problem " +
                                   path + " --out-dir " + dir_ + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("table.impact_velocity_step_mps"), std::string::npos) << r.output;
  for (const auto& entry : std::filesystem::directory_iterator(dir_))
    EXPECT_EQ(entry.path().extension(), ".yaml") << "left behind: " << entry.path();
}

// A position margin over half the knee's range on its bend side (1.2 rad of the
// shipped leg's knee, bent positive) crosses the knee's bounds: refused at load, exit 2
// naming file:line and the key, before any solve. It used to crash the solver's
// restoration phase (exit 139) for margins of 1.5 to 2.5 rad.
TEST_F(LandingCli, APositionMarginThatCrossesTheKneesBoundsExitsTwoNamingIt) {
  for (const char* margin : {"1.5", "2.5", "1e308"}) {
    const std::string path = dir_ + "/margin.yaml";
    {
      std::string t = shipped_text();
      const std::string key = "position_margin_rad: 0.15";
      ASSERT_NE(t.find(key), std::string::npos);
      t.replace(t.find(key), key.size(), std::string("position_margin_rad: ") + margin);
      std::ofstream f(path);
      f << t;
    }
    const auto r = testing::run_tool(tool() + " landing --config " SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml --problem " +
                                     path + json_flag() + " --impact-velocity 2.7 --quiet");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(path + ":"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("limits.position_margin_rad: expected a number in [0, 1.2)"), std::string::npos) << r.output;
  }
}

// A stance tip x the leg cannot reach (beyond its 0.751 m straight length) is refused
// before any solve, naming the key and the value.
TEST_F(LandingCli, UnreachableStanceTipXExitsTwoNamingIt) {
  const std::string path = dir_ + "/far_tip.yaml";
  {
    std::string t = shipped_text();
    const std::string key = "  tip_x_from_hip_m: 0.0";
    t.replace(t.find(key), key.size(), "  tip_x_from_hip_m: 0.9");
    std::ofstream f(path);
    f << t;
  }
  const auto r = testing::run_tool(tool() + " landing --config " SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml --problem " +
                                   path + json_flag() + " --impact-velocity 2.7 --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("stance.tip_x_from_hip_m 0.9"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("iterations"), std::string::npos) << "refused before solving: " << r.output;
}

// A baseline or start pose outside the joints' limits (+-2.4 rad) is a typo: refused
// before solving, naming the key (a 9 rad baseline used to be evaluated and reported).
TEST_F(LandingCli, APoseOutsideTheJointLimitsExitsTwoNamingIt) {
  for (const auto& [from, to, key] :
       {std::tuple{"  q_landing_rad: [0.6, 0.6]", "  q_landing_rad: [9.0, 0.6]", "baseline.q_landing_rad [9.0"},
        std::tuple{"deep:            {q_landing_rad: [1.3, 1.3]", "deep:            {q_landing_rad: [1.3, -2.5]",
                   "starts.deep.q_landing_rad [1.3"}}) {
    const std::string path = dir_ + "/bad_pose.yaml";
    {
      std::string t = shipped_text();
      ASSERT_NE(t.find(from), std::string::npos) << from;
      t.replace(t.find(from), std::string(from).size(), to);
      std::ofstream f(path);
      f << t;
    }
    const auto r = testing::run_tool(tool() + " landing --config " SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml --problem " + path +
                                     json_flag() + " --impact-velocity 2.7 --quiet");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(key), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("position limits"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("iterations"), std::string::npos) << "refused before solving: " << r.output;
  }
}

}  // namespace
}  // namespace springbok::offline_opt

namespace springbok::offline_opt {
namespace {

// A short instance (40 RK4 intervals of 5 ms, the horizon's end-speed bound relaxed to
// 0.5 so that 0.2 s suffices) that Ipopt solves in a few seconds.
LandingSettings small_problem() {
  LandingSettings s = settings();
  s.intervals = 40;
  s.duration_s = 0.2;
  s.rest_velocity_si = 0.5;
  s.starts.resize(1);
  return s;
}

// Ipopt's answer satisfies the KKT conditions of our NLP (evaluated by our own
// functions): stationarity grad f + J' lambda + z = 0 (Ipopt's signs), primal
// feasibility, and multiplier signs. Tolerances: Ipopt stops at a scaled KKT error of
// 1e-6; its scaling divides by at most max(1, |multipliers| / 100) with multipliers of
// O(1..1e2) here, so 1e-5 absolute on stationarity and 1e-6 on feasibility.
TEST(LandingSolve, IpoptOptimumSatisfiesKkt) {
  const model::Model m = sim_leg();
  const LandingSettings s = small_problem();
  LandingOcp ocp(m, s, 1.5);
  ocp.set_start(s.starts[0].gains);
  sqp::OcpAsNlp nlp(ocp);
  sqp::IpoptOptions o;
  o.tolerance = 1e-6;
  o.max_iterations = 500;
  const sqp::IpoptResult r = sqp::solve_with_ipopt(nlp, o);
  ASSERT_TRUE(r.converged) << r.message;
  const int n = nlp.num_variables(), mc = nlp.num_constraints();
  Eigen::VectorXd grad(n), g(mc), xl(n), xu(n), gl(mc), gu(mc);
  ASSERT_TRUE(nlp.gradient(r.x, grad));
  ASSERT_TRUE(nlp.constraints(r.x, g));
  nlp.bounds(xl, xu, gl, gu);
  std::vector<int> rows, cols;
  nlp.jacobian_structure(rows, cols);
  Eigen::VectorXd vals(rows.size());
  ASSERT_TRUE(nlp.jacobian(r.x, vals));
  Eigen::VectorXd stat = grad + r.z;
  for (std::size_t k = 0; k < rows.size(); ++k) stat[cols[k]] += vals[k] * r.lambda[rows[k]];
  EXPECT_LE(stat.cwiseAbs().maxCoeff(), 1e-5);
  double viol = 0;
  for (int i = 0; i < mc; ++i) viol = std::max({viol, gl[i] - g[i], g[i] - gu[i]});
  for (int i = 0; i < n; ++i) viol = std::max({viol, xl[i] - r.x[i], r.x[i] - xu[i]});
  EXPECT_LE(viol, 1e-6);
  // An inactive inequality carries no multiplier (complementarity, 1e-6 slack for the barrier's residue).
  for (int i = 0; i < mc; ++i)
    if (g[i] > gl[i] + 1e-3 && g[i] < gu[i] - 1e-3) {
      EXPECT_LE(std::abs(r.lambda[i]), 1e-4) << "constraint " << i;
    }
  // The optimum is a real landing: gains within their bounds, more regen than the baseline.
  const LandingGains gains = ocp.gains_of(r.x);
  for (int j = 0; j < 2; ++j) {
    EXPECT_GE(gains.kp_nm_per_rad[j], s.kp_bounds[0] - 1e-6);
    EXPECT_LE(gains.kd_nm_s_per_rad[j], s.kd_bounds[1] + 1e-6);
  }
  EXPECT_GT(evaluate_landing(m, s, 1.5, gains).regen_energy_j, evaluate_landing(m, s, 1.5, s.baseline).regen_energy_j);
}

// Our SQP on the same instance from the same start, against Ipopt. Both stop at a
// scaled KKT error of 1e-6. The objective is flat along the gains (measured: K_d apart
// by 2.7e-4, 1.4e-4 relative, q_landing by 9e-6 rad, objectives equal to 1e-6), so the
// gains are compared to 1e-3 relative - what a KKT error of 1e-6 over a reduced-Hessian
// eigenvalue of ~1e-3 allows - and the objective to 1e-6.
TEST(LandingSolve, SqpAndIpoptAgreeFromTheSameStart) {
  const model::Model m = sim_leg();
  const LandingSettings s = small_problem();
  const LandingResult a = solve_landing_from(m, s, 1.5, s.starts[0], LandingSolver::kIpopt, nullptr);
  const LandingResult b = solve_landing_from(m, s, 1.5, s.starts[0], LandingSolver::kSqp, nullptr);
  ASSERT_TRUE(a.converged) << a.status;
  ASSERT_TRUE(b.converged) << b.status;
  std::printf("landing small problem: Ipopt %.9f (%d iterations), SQP %.9f (%d iterations, %s)\n", a.objective, a.iterations,
              b.objective, b.iterations, b.status.c_str());
  EXPECT_NEAR(b.objective, a.objective, 1e-6 * std::abs(a.objective));
  for (int j = 0; j < 2; ++j) {
    EXPECT_NEAR(b.gains.q_landing_rad[j], a.gains.q_landing_rad[j], 1e-3 * std::abs(a.gains.q_landing_rad[j]));
    EXPECT_NEAR(b.gains.kp_nm_per_rad[j], a.gains.kp_nm_per_rad[j], 1e-3 * std::abs(a.gains.kp_nm_per_rad[j]));
    EXPECT_NEAR(b.gains.kd_nm_s_per_rad[j], a.gains.kd_nm_s_per_rad[j], 1e-3 * std::abs(a.gains.kd_nm_s_per_rad[j]));
  }
}

// The placement equality does what it says: our SQP's optimum touches down at the
// stance tip x asked for (the shipped 0.0, and +2 cm, where the free optimum is not),
// and with the row removed the touchdown x moves (the constraint is active: it costs
// energy). 1e-6 m: the solver's feasibility tolerance on this unscaled row.
TEST(LandingSolve, TouchesDownAtTheStanceTipX) {
  const model::Model m = sim_leg();
  LandingSettings s = small_problem();
  LandingSettings free_x = s;
  free_x.constrain_stance_tip_x = false;
  const LandingResult f = solve_landing_from(m, free_x, 1.5, s.starts[0], LandingSolver::kSqp, nullptr);
  ASSERT_TRUE(f.converged) << f.status;
  for (double x : {0.0, 0.02}) {
    s.stance_tip_x_from_hip_m = x;
    const LandingResult r = solve_landing_from(m, s, 1.5, s.starts[0], LandingSolver::kSqp, nullptr);
    ASSERT_TRUE(r.converged) << r.status;
    EXPECT_NEAR(r.predicted.touchdown_tip_x_from_hip_m, x, 1e-6);
    // The same x from the gains alone (the table stores only the gains).
    const auto xs = landing_rollout(m, s, 1.5, r.gains);
    model::Kinematics k;
    model::forward_kinematics<double>(m, xs[0].head<3>(), model::Vec3::Zero(), k);
    EXPECT_NEAR(k.tip.x() - k.hip.x(), x, 1e-6);
    std::printf("landing small problem at 1.5 m/s: tip x %+.3f m: regen %.4f J; free %.4f J at tip x %+.4f m\n", x,
                r.predicted.regen_energy_j, f.predicted.regen_energy_j, f.predicted.touchdown_tip_x_from_hip_m);
    EXPECT_GT(std::abs(f.predicted.touchdown_tip_x_from_hip_m - x), 1e-3) << "the free optimum already sits there";
    EXPECT_LE(r.predicted.regen_energy_j, f.predicted.regen_energy_j + 1e-6) << "a constraint cannot gain energy";
  }
}

// Each joint's current is bounded by its own drive: strong_knee_forward has a 40 A knee
// against a 60 A hip. At 3.5 m/s (the table's fastest impact) the free optimum drives
// the knee to 29.4 A and the hip to 15.7 A (measured, shipped 0.9 fraction: neither
// bound active), so with a design fraction of 0.65 the knee's own bound (26 A) must
// bind, where the hip's (39 A) would let the 29.4 A through. The leg's knee axis has
// the other sign from awesome_leg's: the shipped starts and knee bend are mirrored in
// the knee's angle (the same shapes). 1e-6 A: the solver's feasibility tolerance on
// this unscaled row; 1e-3 A below it still counts as on the bound.
TEST(LandingSolve, EachJointsCurrentStaysWithinItsOwnDrivesLimit) {
  const model::Model m = model::Model::from_config(model::load_leg_config(SPRINGBOK_CONFIG_DIR "/legs/strong_knee_forward.yaml"),
                                                   model::ModelOptions{.rotor_inertia_in_mass_matrix = true});
  ASSERT_LT(m.config.actuators[1].peak_current_a, m.config.actuators[0].peak_current_a);
  LandingSettings s = settings();
  s.design_current_fraction = 0.65;
  s.knee_bend_sign = -s.knee_bend_sign;
  s.starts.resize(1);
  s.starts[0].gains.q_landing_rad[1] = -s.starts[0].gains.q_landing_rad[1];
  const LandingResult r = solve_landing(m, s, 3.5, LandingSolver::kSqp, nullptr);
  ASSERT_TRUE(r.converged) << r.status;
  const double knee_bound = s.design_current_fraction * m.config.actuators[1].peak_current_a;
  const double hip_bound = s.design_current_fraction * m.config.actuators[0].peak_current_a;
  std::printf("strong_knee_forward landing at 3.5 m/s: peak |i_q| hip %.3f A (bound %.1f), knee %.3f A (bound %.1f)\n",
              r.predicted.max_abs_iq_joint_a[0], hip_bound, r.predicted.max_abs_iq_joint_a[1], knee_bound);
  EXPECT_LE(r.predicted.max_abs_iq_joint_a[1], knee_bound + 1e-6);
  EXPECT_GT(r.predicted.max_abs_iq_joint_a[1], knee_bound - 1e-3) << "the knee's own bound is not active here";
  EXPECT_LE(r.predicted.max_abs_iq_joint_a[0], hip_bound + 1e-6);
  EXPECT_TRUE(r.predicted.within_real_limits) << r.predicted.first_violation;
}

}  // namespace
}  // namespace springbok::offline_opt
