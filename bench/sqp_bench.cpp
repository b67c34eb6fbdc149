// sqp_bench: the whole SQP test suite solved by our SQP and by Ipopt (MUMPS) in one
// run. Wall times are the minimum over repeated fresh solves (set-up included for
// both). Ipopt is timed at tol 1e-6 (as our SQP) and, as the accuracy reference for
// optima_agree, at tol 1e-8: at 1e-6 its objective can be off by ~1e-6 relative when
// many bounds are active.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "springbok/model/leg_model.hpp"
#include "springbok/offline_opt/sqp/ipopt_adapter.hpp"
#include "springbok/offline_opt/sqp/problem_suite.hpp"
#include "springbok/offline_opt/sqp/sqp.hpp"
#include "springbok/offline_opt/landing.hpp"
#include "springbok/offline_opt/takeoff.hpp"

namespace sqp = springbok::offline_opt::sqp;
namespace suite = springbok::offline_opt::sqp::suite;

namespace {

// Minimum wall time of f over repetitions (at least min_reps, until ~budget_s spent).
double min_time_s(const std::function<void()>& f, double budget_s, int min_reps = 3) {
  double best = 1e300, total = 0.0;
  for (int rep = 0; rep < 200 && (rep < min_reps || total < budget_s); ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, dt);
    total += dt;
  }
  return best;
}

struct Row {
  std::string name;
  int stages = 0, variables = 0, constraints = 0;
  int sqp_iterations = 0, sqp_qp_iterations = 0, ipopt_iterations = 0, ipopt_iterations_reference = 0;
  double sqp_time_s = 0, ipopt_time_s = 0, ipopt_time_reference_s = 0, sqp_objective = 0, ipopt_objective = 0;
  bool sqp_converged = false, ipopt_converged = false, optima_agree = false;
};

using SqpSolve = std::function<sqp::SqpResult(const sqp::SqpOptions&)>;

// Solves taking seconds (the take-off problem) are timed once: budget_s = 0, min_reps = 1.
Row bench(const std::string& name, int stages, sqp::Nlp& nlp, const SqpSolve& solve_sqp, double budget_s, bool log,
          int min_reps = 3) {
  Row row;
  row.name = name;
  row.stages = stages;
  row.variables = nlp.num_variables();
  row.constraints = nlp.num_constraints();
  sqp::SqpResult ours;
  if (log) {  // one logged solve, outside the timing
    sqp::SqpOptions logged;
    logged.log = &std::cout;
    std::cout << "== " << name << "\n";
    solve_sqp(logged);
  }
  sqp::SqpOptions options;
  options.max_iterations = 300;  // the take-off problem needs ~200 (Ipopt: 192)
  row.sqp_time_s = min_time_s([&] { ours = solve_sqp(options); }, budget_s, min_reps);
  sqp::IpoptResult ipopt, reference;
  row.ipopt_time_s = min_time_s([&] { ipopt = sqp::solve_with_ipopt(nlp); }, budget_s, min_reps);
  sqp::IpoptOptions tight;
  tight.tolerance = 1e-8;
  row.ipopt_time_reference_s = min_time_s([&] { reference = sqp::solve_with_ipopt(nlp, tight); }, budget_s, min_reps);
  row.sqp_iterations = ours.iterations;
  row.sqp_qp_iterations = ours.qp_iterations;
  row.ipopt_iterations = ipopt.iterations;
  row.ipopt_iterations_reference = reference.iterations;
  row.sqp_objective = ours.objective;
  row.ipopt_objective = reference.objective;
  row.sqp_converged = ours.status == sqp::SqpStatus::converged;
  row.ipopt_converged = ipopt.converged && reference.converged;
  row.optima_agree = row.sqp_converged && row.ipopt_converged &&
                     std::abs(ours.objective - reference.objective) <= 1e-6 * std::max(1.0, std::abs(reference.objective));
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Our SQP against Ipopt on the HS and optimal-control suite"};
  std::string json_path;
  double budget_s = 0.3;
  bool log = false, takeoff = true;
  std::string leg_config = SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml", takeoff_config = SPRINGBOK_CONFIG_DIR "/takeoff.yaml";
  app.add_option("--json", json_path, "write the results as JSON to this file");
  app.add_option("--leg-config", leg_config, "leg config (YAML) of the take-off problem");
  app.add_option("--takeoff-config", takeoff_config, "take-off problem config (YAML)");
  std::string only;
  app.add_option("--only", only, "run only the problems whose name contains this string");
  app.add_flag("!--no-takeoff", takeoff, "leave out the take-off coarse and landing problems (~1 min each with both solvers)");
  app.add_option("--budget", budget_s, "seconds of repeated solves per problem and solver (at least 3 solves)");
  app.add_flag("--log", log, "print our SQP's iteration log for each problem (one extra, untimed solve)");
  CLI11_PARSE(app, argc, argv);

  std::vector<Row> rows;
  auto selected = [&](const std::string& name) { return only.empty() || name.find(only) != std::string::npos; };
  for (const auto& c : suite::hock_schittkowski()) {
    if (!selected(c.name)) continue;
    auto nlp = c.make();
    rows.push_back(bench(c.name, 0, *nlp, [&](const sqp::SqpOptions& o) { return sqp::solve_sqp(*nlp, o); }, budget_s, log));
  }
  struct OcpCase {
    std::string name;
    std::function<std::unique_ptr<sqp::OcpProblem>()> make;
  };
  const std::vector<OcpCase> ocps = {
      {"double_integrator_bounded", [] { return suite::make_double_integrator(200, 4.5); }},
      {"double_integrator_bounded", [] { return suite::make_double_integrator(1000, 4.5); }},
      {"pendulum_swing_up", [] { return suite::make_pendulum_swing_up(100); }},
      {"pendulum_swing_up", [] { return suite::make_pendulum_swing_up(200); }},
      {"min_time_double_integrator", [] { return suite::make_min_time_double_integrator(100, 0.8, 0.0); }},
      {"min_time_double_integrator_energy", [] { return suite::make_min_time_double_integrator(500, 0.8, 0.1); }},
  };
  for (const auto& c : ocps) {
    if (!selected(c.name)) continue;
    auto ocp = c.make();
    sqp::OcpAsNlp nlp(*ocp);
    rows.push_back(bench(c.name + "_N" + std::to_string(ocp->num_stages()), ocp->num_stages(), nlp,
                         [&](const sqp::SqpOptions& o) { return sqp::solve_sqp(*ocp, o); }, budget_s, log));
  }

  if (takeoff && selected("takeoff_coarse")) {
    // The take-off coarse problem (docs/takeoff.md) on the Riccati backend (solve_ocp's
    // default), timed once. (The sparse backend on it: docs/sqp.md, Take-off.)
    const springbok::model::Model leg = springbok::model::Model::from_config(springbok::model::load_leg_config(leg_config));
    const springbok::offline_opt::TakeoffSettings settings = springbok::offline_opt::load_takeoff_settings(takeoff_config);
    springbok::offline_opt::TakeoffOcp ocp(leg, settings, settings.stance_intervals, settings.flight_intervals);
    sqp::OcpAsNlp nlp(ocp);
    rows.push_back(bench("takeoff_coarse_riccati", ocp.num_stages(), nlp, [&](const sqp::SqpOptions& o) { return sqp::solve_sqp(ocp, o); },
                         0.0, log, 1));
  }

  if (takeoff && selected("landing_2p7")) {
    // The landing problem (docs/landing.md) at the paper's 2.7 m/s from landing.yaml's first
    // start, Riccati backend (as offline_opt landing), timed once: ~15 s for our SQP.
    const springbok::model::Model leg = springbok::model::Model::from_config(
        springbok::model::load_leg_config(leg_config), springbok::model::ModelOptions{.rotor_inertia_in_mass_matrix = true});
    const auto settings = springbok::offline_opt::load_landing_settings(SPRINGBOK_CONFIG_DIR "/landing.yaml");
    springbok::offline_opt::LandingOcp ocp(leg, settings, 2.7);
    ocp.set_start(settings.starts.front().gains);
    sqp::OcpAsNlp nlp(ocp);
    rows.push_back(bench("landing_2p7_riccati", ocp.num_stages(), nlp, [&](const sqp::SqpOptions& o) { return sqp::solve_sqp(ocp, o); },
                         0.0, log, 1));
  }

  // qp_it: our interior-point iterations (one Riccati or LDL' factorisation each) over all
  // QPs of the solve, restoration phase included; ip_it / ip8_it: Ipopt's iterations.
  std::printf("%-38s %6s %6s %6s | %6s %6s %6s %6s | %10s %10s %10s | %8s %8s | %s\n", "problem", "stages", "n", "m", "sqp_it",
              "qp_it", "ip_it", "ip8_it", "sqp_ms", "ipopt_ms", "ipopt8_ms", "speedup", "speedup8", "agree");
  double worst_ocp = 1e300;
  bool all_agree = true, iterations_ok = true;
  nlohmann::json problems = nlohmann::json::array();
  for (const Row& r : rows) {
    const double speedup = r.ipopt_time_s / r.sqp_time_s, speedup8 = r.ipopt_time_reference_s / r.sqp_time_s;
    std::printf("%-38s %6d %6d %6d | %6d %6d %6d %6d | %10.3f %10.3f %10.3f | %7.1fx %7.1fx | %s\n", r.name.c_str(), r.stages,
                r.variables, r.constraints, r.sqp_iterations, r.sqp_qp_iterations, r.ipopt_iterations, r.ipopt_iterations_reference,
                1e3 * r.sqp_time_s,
                1e3 * r.ipopt_time_s, 1e3 * r.ipopt_time_reference_s, speedup, speedup8, r.optima_agree ? "yes" : "NO");
    all_agree = all_agree && r.optima_agree;
    if (r.stages >= 100) {
      worst_ocp = std::min(worst_ocp, speedup);
      iterations_ok = iterations_ok && r.sqp_iterations <= r.ipopt_iterations;
    }
    problems.push_back({{"name", r.name},
                        {"stages", r.stages},
                        {"variables", r.variables},
                        {"constraints", r.constraints},
                        {"sqp_iterations", r.sqp_iterations},
                        {"sqp_qp_iterations", r.sqp_qp_iterations},
                        {"sqp_time_s", r.sqp_time_s},
                        {"ipopt_iterations", r.ipopt_iterations},
                        {"ipopt_time_s", r.ipopt_time_s},
                        {"ipopt_tol1e-8_iterations", r.ipopt_iterations_reference},
                        {"ipopt_tol1e-8_time_s", r.ipopt_time_reference_s},
                        {"sqp_objective", r.sqp_objective},
                        {"ipopt_objective", r.ipopt_objective},
                        {"optima_agree", r.optima_agree}});
  }
  std::printf("\noptima agree on all %zu problems: %s\n", rows.size(), all_agree ? "yes" : "NO");
  std::printf("worst speed-up on OCPs with >= 100 stages (vs Ipopt at tol 1e-6): %.1fx (target >= 10x)\n", worst_ocp);
  std::printf("SQP iterations <= Ipopt iterations on those OCPs: %s\n", iterations_ok ? "yes" : "NO");
  if (!json_path.empty()) {
    std::ofstream out(json_path);
    if (!out) {
      std::cerr << "sqp_bench: cannot write " << json_path << "\n";
      return 1;
    }
    out << nlohmann::json{{"problems", problems}}.dump(2) << "\n";
  }
  return 0;
}
