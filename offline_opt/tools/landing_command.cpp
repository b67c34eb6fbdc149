// offline_opt landing: the landing optimisation (paper problem 40) at one impact
// velocity; offline_opt landing-table: the compiled table over the impact velocities.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "springbok/cli/cli.hpp"
#include "springbok/model/actuator.hpp"
#include "springbok/model/config_hash.hpp"
#include "springbok/offline_opt/landing.hpp"
#include "springbok/offline_opt/leg_bounds.hpp"

namespace springbok::offline_opt_tool {

namespace {

using offline_opt::LandingEvaluation;
using offline_opt::LandingGains;
using offline_opt::LandingResult;
using offline_opt::LandingSettings;

nlohmann::ordered_json eval_json(const LandingEvaluation& e) {
  nlohmann::ordered_json j;
  j["impact_velocity_mps"] = e.impact_velocity_mps;
  j["predicted_regen_energy_j"] = e.regen_energy_j;
  j["predicted_impact_loss_j"] = e.impact_loss_j;
  j["impulse_ns"] = e.impulse_ns;
  j["touchdown_tip_x_from_hip_m"] = e.touchdown_tip_x_from_hip_m;
  j["impulse_cone_ratio"] = e.impulse_cone_ratio;
  j["max_force_cone_ratio"] = e.max_force_cone_ratio;
  j["min_normal_force_n"] = e.min_normal_force_n;
  j["max_abs_iq_a"] = e.max_abs_iq_a;
  j["max_abs_iq_per_joint_a"] = e.max_abs_iq_joint_a;
  j["min_knee_height_m"] = e.min_knee_height_m;
  j["min_hip_height_m"] = e.min_hip_height_m;
  j["q_range_rad"] = {{"hip", {e.min_q_rad[0], e.max_q_rad[0]}}, {"knee", {e.min_q_rad[1], e.max_q_rad[1]}}};
  j["final_speed_si"] = e.final_speed_si;
  j["final_rest_accel_knee_radps2"] = e.final_rest_accel_knee_radps2;
  j["within_real_limits"] = e.within_real_limits;
  j["first_violation"] = e.first_violation;
  return j;
}

nlohmann::ordered_json gains_json(const LandingGains& g) {
  return {{"q_landing", g.q_landing_rad}, {"kp", g.kp_nm_per_rad}, {"kd", g.kd_nm_s_per_rad}};
}

offline_opt::LandingSolver solver_of(const std::string& s) {
  return s == "ipopt" ? offline_opt::LandingSolver::kIpopt : offline_opt::LandingSolver::kSqp;
}

model::Model load_model(const std::string& config) {
  // The simulator's model: the rotor inertia is physically in B.
  return model::Model::from_config(model::load_leg_config(config), model::ModelOptions{.rotor_inertia_in_mass_matrix = true});
}

LandingSettings load_settings(const std::string& problem, const model::Model& m) {
  LandingSettings s = offline_opt::load_landing_settings(problem, &m);
  try {
    offline_opt::check_stance_tip_x(m, s.stance_tip_x_from_hip_m, s.source);
    offline_opt::check_pose_within_joint_limits(m, s.baseline.q_landing_rad, "baseline.q_landing_rad", s.source);
    for (const auto& start : s.starts)
      offline_opt::check_pose_within_joint_limits(m, start.gains.q_landing_rad, "starts." + start.name + ".q_landing_rad", s.source);
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(std::string("--problem: ") + e.what());
  }
  return s;
}

void check_velocity(const LandingSettings& s, double v) {
  try {
    offline_opt::check_impact_velocity(s, v);
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(std::string("--impact-velocity: ") + e.what());
  }
}

struct LandingOptions {
  std::string config, problem, json, plot, solver = "sqp";
  double impact_velocity = 0;
  bool margin_cost = false, placement_cost = false, quiet = false;
};

void write_nodes_csv(const std::string& path, const model::Model& m, const LandingSettings& s, double v,
                     const LandingGains& g) {
  std::ofstream out(path);
  out << "t_s,z_base_m,q_hip_rad,q_knee_rad,v_base_mps,v_hip_radps,v_knee_radps,f_z_n,iq_hip_a,iq_knee_a,knee_z_m,"
         "battery_power_w\n"
      << std::setprecision(10);
  const auto xs = offline_opt::landing_rollout(m, s, v, g);
  for (std::size_t k = 0; k < xs.size(); ++k) {
    Eigen::Matrix<double, offline_opt::kLandingNw, 1> w;
    w << xs[k], g.q_landing_rad[0], g.q_landing_rad[1], g.kp_nm_per_rad[0], g.kp_nm_per_rad[1], g.kd_nm_s_per_rad[0],
        g.kd_nm_s_per_rad[1];
    const auto nq = offline_opt::landing_node_quantities<double>(m, s, v, w);
    out << k * s.dt();
    for (int i = 0; i < 6; ++i) out << "," << xs[k][i];
    out << "," << nq[offline_opt::kLqForceZ] << "," << nq[offline_opt::kLqCurrentHip] << ","
        << nq[offline_opt::kLqCurrentKnee] << "," << nq[offline_opt::kLqKneeHeight] << ","
        << nq[offline_opt::kLqBatteryPower] << "\n";
  }
}

int run_landing(const LandingOptions& o) {
  cli::require_input_file("--config", o.config);
  cli::require_input_file("--problem", o.problem);
  cli::require_writable_output("--json", o.json);
  if (!o.plot.empty()) cli::require_writable_output("--plot", o.plot);
  const model::Model m = load_model(o.config);
  const LandingSettings s = load_settings(o.problem, m);
  check_velocity(s, o.impact_velocity);
  cli::OutputFile json("--json", o.json);
  std::unique_ptr<cli::OutputFile> plot;
  if (!o.plot.empty()) plot = std::make_unique<cli::OutputFile>("--plot", o.plot);

  std::ostream* log = o.quiet ? nullptr : &std::cout;
  const LandingResult r = offline_opt::solve_landing(m, s, o.impact_velocity, solver_of(o.solver), log);
  if (!r.acceptable) throw std::runtime_error("landing problem not solved from any start: " + r.status);
  if (!r.converged)
    std::cout << "landing: WARNING: the best start reached only the solver's acceptable level (" << r.status << ")\n";
  const double V = o.impact_velocity;
  const double f = s.robustness_velocity_fraction;

  nlohmann::ordered_json j;
  j["impact_velocity_mps"] = V;
  j["kp"] = r.gains.kp_nm_per_rad;
  j["kd"] = r.gains.kd_nm_s_per_rad;
  j["q_landing"] = r.gains.q_landing_rad;
  j["predicted_regen_energy_j"] = r.predicted.regen_energy_j;
  j["predicted_impact_loss_j"] = r.predicted.impact_loss_j;
  j["impulse_ns"] = r.predicted.impulse_ns;
  j["braking_duration_s"] = s.duration_s;
  j["iterations"] = r.iterations;
  j["total_iterations_all_starts"] = r.total_iterations;
  j["solve_time_s"] = r.solve_time_s;
  j["solver"] = r.solver;
  j["status"] = r.status;
  j["converged"] = r.converged;
  j["objective_j"] = r.objective;
  j["best_start"] = s.starts[r.best_start].name;
  nlohmann::ordered_json starts = nlohmann::ordered_json::array();
  for (const auto& st : r.starts)
    starts.push_back({{"name", st.name}, {"converged", st.converged}, {"acceptable", st.acceptable}, {"status", st.status}, {"iterations", st.iterations},
                      {"solve_time_s", st.solve_time_s}, {"objective_j", st.objective}, {"gains", gains_json(st.gains)}});
  j["starts"] = starts;
  j["design"] = eval_json(r.predicted);
  // A finer integration of the same closed loop (10 RK4 substeps): the transcription error.
  j["fine_integration_regen_energy_j"] = offline_opt::evaluate_landing(m, s, V, r.gains, 10).regen_energy_j;
  j["robustness"] = {{"minus", eval_json(offline_opt::evaluate_landing(m, s, V * (1 - f), r.gains))},
                     {"plus", eval_json(offline_opt::evaluate_landing(m, s, V * (1 + f), r.gains))}};
  const LandingEvaluation base = offline_opt::evaluate_landing(m, s, V, s.baseline);
  j["baseline"] = {{"gains", gains_json(s.baseline)}, {"evaluation", eval_json(base)}};
  j["predicted_ratio_over_baseline"] = r.predicted.regen_energy_j / base.regen_energy_j;
  if (o.margin_cost) {
    // The same problem with the margins removed: what the robustness margins cost.
    LandingSettings bare = s;
    bare.design_friction_coefficient = m.config.friction_coefficient;
    bare.position_margin_rad = 0.0;
    bare.min_joint_height_m = 0.01;
    bare.design_current_fraction = 1.0;
    const LandingResult rb = offline_opt::solve_landing(m, bare, V, solver_of(o.solver), log);
    j["without_margins"] = {{"converged", rb.converged}, {"gains", gains_json(rb.gains)},
                            {"predicted_regen_energy_j", rb.predicted.regen_energy_j},
                            {"margin_cost_j", rb.predicted.regen_energy_j - r.predicted.regen_energy_j},
                            {"robustness_minus", eval_json(offline_opt::evaluate_landing(m, bare, V * (1 - f), rb.gains))},
                            {"robustness_plus", eval_json(offline_opt::evaluate_landing(m, bare, V * (1 + f), rb.gains))}};
  }
  if (o.placement_cost) {
    // The same problem with the touchdown tip x free (as before the foot placement):
    // what touching down at stance.tip_x_from_hip_m costs.
    LandingSettings free_x = s;
    free_x.constrain_stance_tip_x = false;
    const LandingResult rf = offline_opt::solve_landing(m, free_x, V, solver_of(o.solver), log);
    j["tip_x_free"] = {{"converged", rf.converged}, {"gains", gains_json(rf.gains)},
                       {"predicted_regen_energy_j", rf.predicted.regen_energy_j},
                       {"touchdown_tip_x_from_hip_m", rf.predicted.touchdown_tip_x_from_hip_m},
                       {"placement_cost_j", rf.predicted.regen_energy_j - r.predicted.regen_energy_j}};
  }
  json.stream() << j.dump(2) << "\n";
  if (plot) {
    const std::string csv = plot->temporary_path() + ".csv";
    write_nodes_csv(csv, m, s, V, r.gains);
    const std::string base_csv = plot->temporary_path() + ".baseline.csv";
    write_nodes_csv(base_csv, m, s, V, s.baseline);
    try {
      cli::run_plot_script("plot_landing.py", {csv, base_csv, plot->temporary_path(), std::to_string(V)}, "--plot " + o.plot);
    } catch (...) {
      std::remove(csv.c_str());
      std::remove(base_csv.c_str());
      throw;
    }
    std::remove(csv.c_str());
    std::remove(base_csv.c_str());
  }
  cli::commit_all({&json, plot.get()});
  std::cout << "landing: q_landing [" << r.gains.q_landing_rad[0] << ", " << r.gains.q_landing_rad[1] << "] rad, Kp ["
            << r.gains.kp_nm_per_rad[0] << ", " << r.gains.kp_nm_per_rad[1] << "], Kd [" << r.gains.kd_nm_s_per_rad[0]
            << ", " << r.gains.kd_nm_s_per_rad[1] << "], touchdown tip x " << r.predicted.touchdown_tip_x_from_hip_m
            << " m, predicted regen " << r.predicted.regen_energy_j
            << " J (baseline " << base.regen_energy_j << " J), " << r.iterations << " iterations, " << r.solve_time_s
            << " s; wrote " << o.json << "\n";
  return 0;
}

struct TableOptions {
  std::string config, problem, out_dir, plot, json, solver = "sqp", commit;
  bool quiet = false;
};

int run_landing_table(const TableOptions& o) {
  cli::require_input_file("--config", o.config);
  cli::require_input_file("--problem", o.problem);
  if (!std::filesystem::is_directory(o.out_dir)) throw cli::UsageError("--out-dir: no such directory: " + o.out_dir);
  const model::LegConfig leg = model::load_leg_config(o.config);
  const model::Model m = load_model(o.config);
  const LandingSettings s = load_settings(o.problem, m);
  cli::OutputFile table("--out-dir", o.out_dir + "/landing_table.cpp");
  std::unique_ptr<cli::OutputFile> plot, json;
  if (!o.plot.empty()) plot = std::make_unique<cli::OutputFile>("--plot", o.plot);
  if (!o.json.empty()) json = std::make_unique<cli::OutputFile>("--json", o.json);
  std::ostream* log = o.quiet ? nullptr : &std::cout;

  // Continuation in the impact velocity: the entry nearest the paper's 2.7 m/s is solved
  // from every start of landing.yaml; each further entry, outward in both directions,
  // starts from its neighbour's optimum (close to its own, so few iterations), and falls
  // back to every start if that fails. Deterministic: same order, same starts.
  const std::vector<double> velocities = offline_opt::landing_table_velocities(s);
  const int n = static_cast<int>(velocities.size()) - 1;
  int centre = 0;
  for (int i = 0; i <= n; ++i)
    if (std::abs(velocities[i] - 2.7) < std::abs(velocities[centre] - 2.7)) centre = i;
  std::vector<LandingResult> results(velocities.size());
  const auto solver = solver_of(o.solver);
  auto solve_at = [&](int i, const LandingGains* from) {
    const double v = velocities[i];
    LandingResult r;
    if (from) {
      r = offline_opt::solve_landing_from(m, s, v, {"continuation", *from}, solver, nullptr);
      r.best_start = -1;
    }
    if (!from || !r.converged) {
      const int tried = from ? r.iterations : 0;
      const double t = from ? r.solve_time_s : 0.0;
      r = offline_opt::solve_landing(m, s, v, solver, nullptr);
      r.total_iterations += tried;
      r.solve_time_s += t;
    }
    if (!r.converged) throw std::runtime_error("landing table: no start converged at " + std::to_string(v) + " m/s: " + r.status);
    if (log)
      *log << std::fixed << std::setprecision(3) << "landing-table: v " << v << " m/s: q [" << r.gains.q_landing_rad[0]
           << ", " << r.gains.q_landing_rad[1] << "], Kp [" << r.gains.kp_nm_per_rad[0] << ", " << r.gains.kp_nm_per_rad[1]
           << "], Kd [" << r.gains.kd_nm_s_per_rad[0] << ", " << r.gains.kd_nm_s_per_rad[1] << "], regen "
           << r.predicted.regen_energy_j << " J, tip x " << r.predicted.touchdown_tip_x_from_hip_m << " m, start " << (r.best_start < 0 ? "continuation" : s.starts[r.best_start].name)
           << ", " << r.total_iterations << " it, " << r.solve_time_s << " s" << std::defaultfloat << std::setprecision(6)
           << std::endl;
    results[i] = std::move(r);
  };
  solve_at(centre, nullptr);
  for (int i = centre + 1; i <= n; ++i) solve_at(i, &results[i - 1].gains);
  for (int i = centre - 1; i >= 0; --i) solve_at(i, &results[i + 1].gains);

  std::vector<offline_opt::LandingTableRow> rows;
  nlohmann::ordered_json entries = nlohmann::ordered_json::array();
  const double f = s.robustness_velocity_fraction;
  for (int i = 0; i <= n; ++i) {
    const double v = velocities[i];
    LandingResult& r = results[i];
    const auto minus = offline_opt::evaluate_landing(m, s, v * (1 - f), r.gains);
    const auto plus = offline_opt::evaluate_landing(m, s, v * (1 + f), r.gains);
    entries.push_back({{"impact_velocity_mps", v}, {"gains", gains_json(r.gains)},
                       {"predicted_regen_energy_j", r.predicted.regen_energy_j},
                       {"predicted_impact_loss_j", r.predicted.impact_loss_j}, {"iterations", r.total_iterations},
                       {"solve_time_s", r.solve_time_s},
                       {"start", r.best_start < 0 ? std::string("continuation") : s.starts[r.best_start].name},
                       {"design", eval_json(r.predicted)}, {"minus", eval_json(minus)}, {"plus", eval_json(plus)}});
    rows.push_back({v, std::move(r)});
  }
  // The sources the table is computed from: the solver, the physics, this tool's file
  // handling, and the two input files (paths from the repository's top, as make runs it).
  const std::string commit =
      o.commit.empty() ? offline_opt::source_commit(".", {"model", "offline_opt", "cli", o.config, o.problem}) : o.commit;
  table.stream() << offline_opt::landing_table_source(rows, s, model::leg_config_hash(leg), o.solver, commit);
  nlohmann::ordered_json j;
  j["solver"] = o.solver;
  j["entries"] = entries;
  if (json) json->stream() << j.dump(2) << "\n";
  if (plot) {
    const std::string tmp = plot->temporary_path() + ".json";
    {
      std::ofstream t(tmp);
      t << j.dump() << "\n";
    }
    try {
      cli::run_plot_script("plot_landing_table.py", {tmp, plot->temporary_path()}, "--plot " + o.plot);
    } catch (...) {
      std::remove(tmp.c_str());
      throw;
    }
    std::remove(tmp.c_str());
  }
  cli::commit_all({&table, json.get(), plot.get()});
  std::cout << "landing-table: " << rows.size() << " entries written to " << o.out_dir << "/landing_table.cpp\n";
  return 0;
}

}  // namespace

Command add_landing_command(CLI::App& app) {
  auto o = std::make_shared<LandingOptions>();
  CLI::App* c = app.add_subcommand("landing", "Landing configuration and impedance for the most regenerated energy (problem 40)");
  cli::input_file(c->add_option("--config", o->config, "Leg config (YAML)"))->required();
  cli::input_file(c->add_option("--problem", o->problem, "Landing problem settings (config/landing.yaml)"))->required();
  c->add_option("--impact-velocity", o->impact_velocity, "Downward tip speed at touchdown [m/s], > 0")->required();
  cli::output_file(c->add_option("--json", o->json, "Summary JSON"))->required();
  cli::output_file(c->add_option("--plot", o->plot, "Braking plot (PNG)"));
  c->add_option("--solver", o->solver, "sqp (ours) or ipopt")->check(CLI::IsMember({"sqp", "ipopt"}));
  c->add_flag("--margin-cost", o->margin_cost, "Also solve without the design margins and report what they cost");
  c->add_flag("--placement-cost", o->placement_cost,
              "Also solve with the touchdown tip x free and report what the foot placement costs");
  c->add_flag("--quiet", o->quiet, "No iteration log");
  auto t = std::make_shared<TableOptions>();
  CLI::App* tc = app.add_subcommand("landing-table", "The compiled landing table over the impact velocities of landing.yaml");
  cli::input_file(tc->add_option("--config", t->config, "Leg config (YAML)"))->required();
  cli::input_file(tc->add_option("--problem", t->problem, "Landing problem settings (config/landing.yaml)"))->required();
  tc->add_option("--out-dir", t->out_dir, "Directory of the generated table (trajectories/generated)")->required();
  cli::output_file(tc->add_option("--plot", t->plot, "Plot of the table against impact velocity (PNG)"));
  cli::output_file(tc->add_option("--json", t->json, "Summary JSON of every entry"));
  tc->add_option("--solver", t->solver, "sqp (ours) or ipopt")->check(CLI::IsMember({"sqp", "ipopt"}))->capture_default_str();
  tc->add_option("--commit", t->commit, "Source commit recorded in the provenance (default: HEAD of the current directory's repository, '-dirty' appended "
                 "when model/, offline_opt/, cli/ or the --config/--problem file has uncommitted changes)");
  tc->add_flag("--quiet", t->quiet, "No progress lines");
  return [o, c, t, tc]() {
    if (c->parsed()) return run_landing(*o);
    if (tc->parsed()) return run_landing_table(*t);
    return -1;
  };
}

}  // namespace springbok::offline_opt_tool
