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
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

#include "springbok/cli/cli.hpp"
#include "springbok/model/leg_model.hpp"
#include "springbok/solver_ipopt/ipopt_adapter.hpp"
#include "springbok/problem_suite/problem_suite.hpp"
#include "springbok/solver/sqp.hpp"
#include "springbok/offline_opt/landing.hpp"
#include "springbok/offline_opt/takeoff.hpp"

namespace sqp = springbok::solver;
namespace suite = springbok::solver::suite;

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

// An OCP that forwards every call to another and adds up the wall time spent in its stage
// functions: the same evaluation code serves both solvers, so this splits each solver's
// time into evaluation and everything else (its own linear algebra and logic).
class EvaluationTimedOcp final : public sqp::ForwardingOcp {
 public:
  using ForwardingOcp::ForwardingOcp;
  double evaluation_s = 0.0;

  bool evaluate(int stage, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec p, double& cost, sqp::Vec next_state,
                sqp::Vec path) override {
    return timed([&] { return ForwardingOcp::evaluate(stage, x, u, p, cost, next_state, path); });
  }
  bool evaluate_derivatives(int stage, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec p, sqp::Vec cost_gradient,
                            sqp::Mat dynamics_jacobian, sqp::Mat path_jacobian) override {
    return timed(
        [&] { return ForwardingOcp::evaluate_derivatives(stage, x, u, p, cost_gradient, dynamics_jacobian, path_jacobian); });
  }
  bool evaluate_hessian(int stage, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec p, double cost_weight,
                        sqp::ConstVec dynamics_weights, sqp::ConstVec path_weights, sqp::Mat hessian) override {
    return timed([&] {
      return ForwardingOcp::evaluate_hessian(stage, x, u, p, cost_weight, dynamics_weights, path_weights, hessian);
    });
  }
  bool evaluate_derivatives_and_hessian(int stage, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec p, double cost_weight,
                                        sqp::ConstVec dynamics_weights, sqp::ConstVec path_weights, sqp::Vec cost_gradient,
                                        sqp::Mat dynamics_jacobian, sqp::Mat path_jacobian, sqp::Mat hessian) override {
    return timed([&] {
      return ForwardingOcp::evaluate_derivatives_and_hessian(stage, x, u, p, cost_weight, dynamics_weights, path_weights,
                                                             cost_gradient, dynamics_jacobian, path_jacobian, hessian);
    });
  }

 private:
  template <class F>
  bool timed(const F& f) {
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = f();
    evaluation_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return ok;
  }
};

// One solve by each solver through EvaluationTimedOcp (outside the timed repetitions: the
// clock calls add a few per cent to the small problems' evaluation).
struct EvaluationSplit {
  double sqp_total_s = 0, sqp_evaluation_s = 0, ipopt_total_s = 0, ipopt_evaluation_s = 0;
  int sqp_iterations = 0, ipopt_iterations = 0;  ///< must equal the timed solves' (the decorator only forwards)
  /// The speed-up if the evaluation cost nothing for both solvers, and if everything but
  /// the evaluation cost nothing. Scaling the evaluation's cost by any factor c gives
  /// (I_rest + c I_eval) / (S_rest + c S_eval), which is monotone in c: the speed-up at
  /// any evaluation speed lies between these two.
  double speedup_without_evaluation() const {
    return (ipopt_total_s - ipopt_evaluation_s) / (sqp_total_s - sqp_evaluation_s);
  }
  double speedup_of_evaluation_alone() const { return ipopt_evaluation_s / sqp_evaluation_s; }
  /// The speed-up if everything of ours but the evaluation (QP, SQP logic) cost nothing:
  /// the ceiling of any QP-side work at these iteration counts.
  double speedup_with_a_free_solver() const { return ipopt_total_s / sqp_evaluation_s; }
};

double hessian_us_per_stage_of(sqp::OcpProblem& ocp) {
  sqp::OcpAsNlp nlp(ocp);
  const sqp::OcpLayout& L = nlp.layout();
  Eigen::VectorXd z(nlp.num_variables());
  nlp.initial_point(z);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < z.size(); ++i) z[i] += 1e-3 * u(rng);
  Eigen::VectorXd lambda(nlp.num_constraints());
  for (int i = 0; i < lambda.size(); ++i) lambda[i] = u(rng);
  const int np = L.num_parameters;
  std::vector<Eigen::MatrixXd> hessians;
  for (const auto& s : L.stages) hessians.emplace_back(s.nx + s.nu + np, s.nx + s.nu + np);
  double best_s = 1e300;
  for (int rep = 0; rep < 5; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < L.stages.size(); ++k) {
      const auto& s = L.stages[k];
      const Eigen::VectorXd dynamics_weights = -lambda.segment(s.d_offset, s.nx_next);
      ocp.evaluate_hessian(static_cast<int>(k), z.segment(s.x_offset, s.nx), z.segment(s.x_offset + s.nx, s.nu), z.tail(np),
                           1.0, dynamics_weights, lambda.segment(s.g_offset, s.ng), hessians[k]);
    }
    best_s = std::min(best_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return 1e6 * best_s / static_cast<double>(L.stages.size());
}

sqp::SqpOptions bench_sqp_options() {
  sqp::SqpOptions options;
  options.max_iterations = 300;  // the take-off problem needs ~200 (Ipopt: 192)
  return options;
}

// Of `reps` solves by each solver, the one of least wall time.
EvaluationSplit split_evaluation(sqp::OcpProblem& ocp, int reps) {
  EvaluationTimedOcp timed(ocp);
  sqp::OcpAsNlp nlp(timed);
  EvaluationSplit split;
  split.sqp_total_s = split.ipopt_total_s = 1e300;
  for (int rep = 0; rep < reps; ++rep) {
    timed.evaluation_s = 0.0;
    auto t0 = std::chrono::steady_clock::now();
    split.sqp_iterations = sqp::solve_sqp(timed, bench_sqp_options()).iterations;
    double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (total_s < split.sqp_total_s) {
      split.sqp_total_s = total_s;
      split.sqp_evaluation_s = timed.evaluation_s;
    }
    timed.evaluation_s = 0.0;
    t0 = std::chrono::steady_clock::now();
    split.ipopt_iterations = sqp::solve_with_ipopt(nlp).iterations;
    total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (total_s < split.ipopt_total_s) {
      split.ipopt_total_s = total_s;
      split.ipopt_evaluation_s = timed.evaluation_s;
    }
  }
  return split;
}

// Microseconds per stage of one evaluate_hessian pass over all stages of `ocp` by the
// given derivative path, at its initial point moved by 1e-3 and with multipliers of both
// signs (the least of a few passes); < 0 when the problem has no such path.
double hessian_us_per_stage(sqp::OcpProblem& ocp, sqp::DerivativePath path) {
  if (!ocp.set_derivative_path(path)) return path == sqp::DerivativePath::kFast ? hessian_us_per_stage_of(ocp) : -1.0;
  const double us = hessian_us_per_stage_of(ocp);
  ocp.set_derivative_path(sqp::DerivativePath::kFast);
  return us;
}

struct Row {
  std::string name;
  int stages = 0, variables = 0, constraints = 0;
  int sqp_iterations = 0, sqp_qp_iterations = 0, ipopt_iterations = 0, ipopt_iterations_reference = 0;
  double sqp_time_s = 0, ipopt_time_s = 0, ipopt_time_reference_s = 0, sqp_objective = 0, ipopt_objective = 0;
  bool sqp_converged = false, ipopt_converged = false, optima_agree = false;
  bool has_split = false;  ///< OCPs only
  EvaluationSplit split;
  double hessian_us = -1, hessian_us_reference = -1;  ///< per stage, fast / nested-dual path (OCPs)
};

using SqpSolve = std::function<sqp::SqpResult(const sqp::SqpOptions&)>;

// Solves taking seconds (the take-off problem) are timed once: budget_s = 0, min_reps = 1.
Row bench(const std::string& name, int stages, sqp::Nlp& nlp, const SqpSolve& solve_sqp, double budget_s, bool log,
          int min_reps = 3, sqp::OcpProblem* ocp = nullptr) {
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
  row.sqp_time_s = min_time_s([&] { ours = solve_sqp(bench_sqp_options()); }, budget_s, min_reps);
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
  if (ocp) {
    row.hessian_us = hessian_us_per_stage(*ocp, sqp::DerivativePath::kFast);
    row.hessian_us_reference = hessian_us_per_stage(*ocp, sqp::DerivativePath::kReference);
    row.has_split = true;
    row.split = split_evaluation(*ocp, min_reps);
    if (row.split.sqp_iterations != row.sqp_iterations || row.split.ipopt_iterations != row.ipopt_iterations)
      throw std::logic_error(name + ": the evaluation-timed solves took other iterations than the timed ones");
  }
  return row;
}

void print_header() {
  // qp_it: our interior-point iterations (one Riccati or LDL' factorisation each) over all
  // QPs of the solve, restoration phase included; ip_it / ip8_it: Ipopt's iterations.
  std::printf("%-38s %6s %6s %6s | %6s %6s %6s %6s | %10s %10s %10s | %8s %8s | %s\n", "problem", "stages", "n", "m", "sqp_it",
              "qp_it", "ip_it", "ip8_it", "sqp_ms", "ipopt_ms", "ipopt8_ms", "speedup", "speedup8", "agree");
}

void print_row(const Row& r) {
  std::printf("%-38s %6d %6d %6d | %6d %6d %6d %6d | %10.3f %10.3f %10.3f | %7.1fx %7.1fx | %s\n", r.name.c_str(), r.stages,
              r.variables, r.constraints, r.sqp_iterations, r.sqp_qp_iterations, r.ipopt_iterations, r.ipopt_iterations_reference,
              1e3 * r.sqp_time_s, 1e3 * r.ipopt_time_s, 1e3 * r.ipopt_time_reference_s, r.ipopt_time_s / r.sqp_time_s,
              r.ipopt_time_reference_s / r.sqp_time_s, r.optima_agree ? "yes" : "NO");
  std::fflush(stdout);  // a row as soon as it is measured: the take-off and landing take ~1 min each
}

nlohmann::json row_json(const Row& r) {
  nlohmann::json j = {{"name", r.name},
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
                      {"optima_agree", r.optima_agree}};
  if (r.has_split) {
    j["sqp_evaluation_fraction"] = r.split.sqp_evaluation_s / r.split.sqp_total_s;
    j["ipopt_evaluation_fraction"] = r.split.ipopt_evaluation_s / r.split.ipopt_total_s;
    j["speedup_without_evaluation"] = r.split.speedup_without_evaluation();
    j["speedup_of_evaluation_alone"] = r.split.speedup_of_evaluation_alone();
    j["speedup_with_a_free_solver"] = r.split.speedup_with_a_free_solver();
    j["hessian_us_per_stage"] = r.hessian_us;
    j["hessian_us_per_stage_reference"] =
        r.hessian_us_reference >= 0 ? nlohmann::json(r.hessian_us_reference) : nlohmann::json(nullptr);
  }
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Our SQP against Ipopt on the HS and optimal-control suite", "sqp_bench"};
  std::string json_path;
  double budget_s = 0.3;
  bool log = false, takeoff = true;
  std::string leg_config = SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml", takeoff_config = SPRINGBOK_CONFIG_DIR "/takeoff.yaml";
  springbok::cli::output_file(app.add_option("--json", json_path, "write the results as JSON to this file"));
  // The defaults count as inputs too (capture_default_str): --json on config/takeoff.yaml is refused.
  springbok::cli::input_file(
      app.add_option("--leg-config", leg_config, "leg config (YAML) of the take-off and landing problems")->capture_default_str());
  springbok::cli::input_file(app.add_option("--takeoff-config", takeoff_config, "take-off problem config (YAML)")->capture_default_str());
  std::string only;
  app.add_option("--only", only, "run only the problems whose name contains this string");
  app.add_flag("!--no-takeoff", takeoff, "leave out the take-off coarse and landing problems (~20 s and ~10 s: both solvers, timed once, then once more for the evaluation split)");
  app.add_option("--budget", budget_s, "seconds of repeated solves per problem and solver (at least 3 solves)");
  app.add_flag("--log", log, "print our SQP's iteration log for each problem (one extra, untimed solve)");
  return springbok::cli::run(app, argc, argv, [&] {
    if (!(budget_s >= 0.0 && budget_s <= 3600.0))
      throw springbok::cli::UsageError("--budget: expected seconds in [0, 3600], got " + std::to_string(budget_s));
    auto selected = [&](const std::string& name) { return only.empty() || name.find(only) != std::string::npos; };
    // Everything that can fail on the user's input fails here, before minutes of solves.
    std::optional<springbok::cli::OutputFile> json_out;
    if (!json_path.empty()) json_out.emplace("--json", json_path);
    const bool run_takeoff = takeoff && selected("takeoff_coarse_riccati"), run_landing = takeoff && selected("landing_2p7_riccati");
    std::optional<springbok::model::LegConfig> leg_cfg;
    std::optional<springbok::offline_opt::TakeoffSettings> takeoff_settings;
    std::optional<springbok::offline_opt::LandingSettings> landing_settings;
    if (run_takeoff || run_landing) leg_cfg = springbok::model::load_leg_config(leg_config);
    if (run_takeoff) takeoff_settings = springbok::offline_opt::load_takeoff_settings(takeoff_config);
    if (run_landing) landing_settings = springbok::offline_opt::load_landing_settings(SPRINGBOK_CONFIG_DIR "/landing.yaml");

    std::vector<Row> rows;
    auto add = [&](Row row) {
      if (rows.empty()) print_header();
      print_row(row);
      rows.push_back(std::move(row));
    };
    for (const auto& c : suite::hock_schittkowski()) {
      if (!selected(c.name)) continue;
      auto nlp = c.make();
      add(bench(c.name, 0, *nlp, [&](const sqp::SqpOptions& o) { return sqp::solve_sqp(*nlp, o); }, budget_s, log));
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
      auto ocp = c.make();
      const std::string name = c.name + "_N" + std::to_string(ocp->num_stages());
      if (!selected(name)) continue;
      sqp::OcpAsNlp nlp(*ocp);
      add(bench(name, ocp->num_stages(), nlp, [&](const sqp::SqpOptions& o) { return sqp::solve_sqp(*ocp, o); }, budget_s, log, 3,
                ocp.get()));
    }

    if (run_takeoff) {
      // The take-off coarse problem (docs/takeoff.md) on the Riccati backend (solve_ocp's
      // default), timed once. (The sparse backend on it: docs/sqp.md, Take-off.)
      const springbok::model::Model leg = springbok::model::Model::from_config(*leg_cfg);
      springbok::offline_opt::TakeoffOcp ocp(leg, *takeoff_settings, takeoff_settings->stance_intervals,
                                            takeoff_settings->flight_intervals);
      sqp::OcpAsNlp nlp(ocp);
      add(bench("takeoff_coarse_riccati", ocp.num_stages(), nlp, [&](const sqp::SqpOptions& o) { return sqp::solve_sqp(ocp, o); },
                0.0, log, 1, &ocp));
    }
    if (run_landing) {
      // The landing problem (docs/landing.md) at the paper's 2.7 m/s from landing.yaml's
      // first start, Riccati backend (as offline_opt landing), timed once.
      const springbok::model::Model leg =
          springbok::model::Model::from_config(*leg_cfg, springbok::model::ModelOptions{.rotor_inertia_in_mass_matrix = true});
      springbok::offline_opt::LandingOcp ocp(leg, *landing_settings, 2.7);
      ocp.set_start(landing_settings->starts.front().gains);
      sqp::OcpAsNlp nlp(ocp);
      add(bench("landing_2p7_riccati", ocp.num_stages(), nlp, [&](const sqp::SqpOptions& o) { return sqp::solve_sqp(ocp, o); },
                0.0, log, 1, &ocp));
    }
    if (rows.empty()) throw springbok::cli::UsageError("--only: no problem's name contains '" + only + "'");

    double worst_ocp = 1e300;
    bool all_agree = true, iterations_ok = true;
    nlohmann::json problems = nlohmann::json::array();
    for (const Row& r : rows) {
      all_agree = all_agree && r.optima_agree;
      if (r.stages >= 100) {
        worst_ocp = std::min(worst_ocp, r.ipopt_time_s / r.sqp_time_s);
        iterations_ok = iterations_ok && r.sqp_iterations <= r.ipopt_iterations;
      }
      problems.push_back(row_json(r));
    }
    // Where the time goes (one extra solve each, stage functions timed): the share of the
    // evaluation in each solver's time; the speed-up without evaluation (no_eval) and of the
    // evaluation alone (eval_only), between which it lies at any evaluation speed; and with
    // our solver's own work free (free_solver), the most any QP-side work could reach.
    if (std::any_of(rows.begin(), rows.end(), [](const Row& r) { return r.has_split; }))
      std::printf("\n%-38s | %9s %10s | %9s %9s %11s\n", "OCP", "sqp_eval", "ipopt_eval", "no_eval", "eval_only", "free_solver");
    for (const Row& r : rows) {
      if (!r.has_split) continue;
      std::printf("%-38s | %8.0f%% %9.0f%% | %8.1fx %8.1fx %10.1fx\n", r.name.c_str(),
                  100.0 * r.split.sqp_evaluation_s / r.split.sqp_total_s,
                  100.0 * r.split.ipopt_evaluation_s / r.split.ipopt_total_s, r.split.speedup_without_evaluation(),
                  r.split.speedup_of_evaluation_alone(), r.split.speedup_with_a_free_solver());
    }
    // The stage Hessian (evaluate_hessian, all stages, one pass) by the problem's fast
    // path and by its nested-dual reference, in the same run.
    std::printf("\n%-38s | %14s %14s %8s\n", "OCP", "hessian_us", "reference_us", "ratio");
    for (const Row& r : rows) {
      if (!r.has_split) continue;
      if (r.hessian_us_reference >= 0)
        std::printf("%-38s | %14.2f %14.2f %7.1fx\n", r.name.c_str(), r.hessian_us, r.hessian_us_reference,
                    r.hessian_us_reference / r.hessian_us);
      else
        std::printf("%-38s | %14.2f %14s %8s\n", r.name.c_str(), r.hessian_us, "-", "-");
    }
    std::printf("\noptima agree on all %zu problems: %s\n", rows.size(), all_agree ? "yes" : "NO");
    if (worst_ocp < 1e300)
      std::printf("worst speed-up on OCPs with >= 100 stages (vs Ipopt at tol 1e-6): %.1fx (target >= 10x)\n", worst_ocp);
    else
      std::printf("no OCP with >= 100 stages among the problems run\n");
    std::printf("SQP iterations <= Ipopt iterations on those OCPs: %s\n", iterations_ok ? "yes" : "NO");
    if (json_out) {
      json_out->stream() << nlohmann::json{{"problems", problems}}.dump(2) << "\n";
      json_out->commit();
    }
    return 0;
  });
}
