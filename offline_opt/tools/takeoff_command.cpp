// offline_opt takeoff: the paper's take-off optimisation (problem 21), coarse then
// refined at 1 kHz; node CSVs, a Fig. 9 plot and a summary JSON.
#include <algorithm>
#include <cmath>
#include <cctype>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "springbok/cli/cli.hpp"
#include "springbok/model/actuator.hpp"
#include "springbok/model/config_hash.hpp"
#include "springbok/offline_opt/leg_bounds.hpp"
#include "springbok/offline_opt/table_writer.hpp"
#include "springbok/offline_opt/takeoff_analysis.hpp"

namespace springbok::offline_opt_tool {

namespace {

struct TakeoffOptions {
  std::string config, problem, out_dir, json, solver = "sqp", refine_solver;
  std::string table, table_dir = "trajectories/generated", commit, apex_tip_height;
  bool quiet = false, no_refine = false;
};

// A table name becomes a C++ identifier and a file name.
void check_table_name(const std::string& name) {
  const bool ok = !name.empty() && std::isalpha(static_cast<unsigned char>(name[0])) &&
                  std::all_of(name.begin(), name.end(), [](char c) {
                    return std::islower(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) || c == '_';
                  });
  if (!ok) throw cli::UsageError("--table: expected a name of lower-case letters, digits and '_' starting with a letter, got '" + name + "'");
}

offline_opt::SolverChoice solver_of(const std::string& name) {
  if (name == "ipopt") return offline_opt::SolverChoice::kIpopt;
  return name == "ip" ? offline_opt::SolverChoice::kInteriorPoint : offline_opt::SolverChoice::kSqp;
}

// What the provenance records about how the table was solved.
std::string solver_settings(const TakeoffOptions& o, const offline_opt::TakeoffSettings& s) {
  std::ostringstream t;
  t << o.solver << " tol " << s.tolerance << " max_iter " << s.max_iterations << "; coarse " << s.stance_intervals << "+"
    << s.flight_intervals << " intervals, steps in [" << s.dt_min_s << ", " << s.dt_max_s << "] s; ";
  if (o.no_refine)
    t << "NOT re-solved at " << s.refined_dt_s << " s: the coarse optimum re-sampled (its interval defects at the "
      << "phase stretch are not repaired)";
  else
    t << "re-solved by " << o.refine_solver << " on the " << s.refined_dt_s
      << " s grid (stance step fixed, flight step within +-" << offline_opt::kRefinedFlightStepRange * 100
      << " %), warm-started; flight re-sampled at " << s.refined_dt_s << " s from the exact between-node trajectory";
  return t.str();
}

void write_nodes_csv(std::ostream& out, const model::Model& m, const offline_opt::TakeoffTrajectory& t) {
  out << "t_s,phase,z_base_m,q_hip_rad,q_knee_rad,v_base_mps,v_hip_radps,v_knee_radps,a_base_mps2,a_hip_radps2,"
         "a_knee_radps2,f_x_n,f_z_n,tau_hip_nm,tau_knee_nm,iq_hip_a,iq_knee_a,guide_force_n,tip_z_m\n"
      << std::setprecision(10);
  for (int k = 0; k <= t.intervals(); ++k) {
    const auto& x = t.x[k];
    const auto nq = offline_opt::node_quantities<double>(m, m.config.friction_coefficient, x);
    out << t.time_of(k) << "," << (k < t.stance_intervals ? "stance" : "flight");
    for (int i = 0; i < offline_opt::kTakeoffNx; ++i) out << "," << x[i];
    out << "," << nq[offline_opt::kTorqueHip] << "," << nq[offline_opt::kTorqueKnee] << "," << nq[offline_opt::kCurrentHip]
        << "," << nq[offline_opt::kCurrentKnee] << "," << nq[offline_opt::kGuideForce] << "," << nq[offline_opt::kTipHeight]
        << "\n";
  }
}

int run_takeoff(const TakeoffOptions& o) {
  cli::require_input_file("--config", o.config);
  cli::require_input_file("--problem", o.problem);
  if (!std::filesystem::is_directory(o.out_dir)) throw cli::UsageError("--out: no such directory: " + o.out_dir);
  const std::string dir = o.out_dir + "/";
  cli::OutputFile coarse_csv("--out", dir + "takeoff_coarse.csv"), refined_csv("--out", dir + "takeoff_refined.csv"),
      plot("--out", dir + "takeoff.png"), json("--json", o.json);
  std::unique_ptr<cli::OutputFile> table;
  if (!o.table.empty()) {
    check_table_name(o.table);
    if (!std::filesystem::is_directory(o.table_dir)) throw cli::UsageError("--table-dir: no such directory: " + o.table_dir);
    if (o.commit.empty()) throw cli::UsageError("--table: give --commit SHA (the generating commit recorded in the provenance)");
    table = std::make_unique<cli::OutputFile>("--table-dir", o.table_dir + "/thrust_" + o.table + ".cpp");
  }

  const model::Model m = model::Model::from_config(model::load_leg_config(o.config));
  offline_opt::TakeoffSettings s = offline_opt::load_takeoff_settings(o.problem, &m);
  try {
    offline_opt::check_stance_tip_x(m, s.stance_tip_x_from_hip_m, o.problem);
    offline_opt::check_pose_within_joint_limits(m, s.guess_pose_rad, "initial_guess.pose_rad", o.problem);
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(std::string("--problem: ") + e.what());
  }
  if (!o.apex_tip_height.empty()) {
    double h = -1;
    std::size_t used = 0;
    try {
      h = std::stod(o.apex_tip_height, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != o.apex_tip_height.size() || !std::isfinite(h) || h <= 0 || h > 10)
      throw cli::UsageError("--apex-tip-height: expected a height in (0, 10] m, got '" + o.apex_tip_height + "'");
    s.target_apex_tip_height_m = h;
  }
  const auto solver = solver_of(o.solver);
  std::ostream* log = o.quiet ? nullptr : &std::cout;
  const auto refine_solver = solver_of(o.refine_solver);
  const offline_opt::TakeoffResult r = offline_opt::solve_takeoff(m, s, solver, refine_solver, log, !o.no_refine);
  if (!r.coarse.acceptable) {
    if (s.targets_height()) {
      // The family's request is a constraint: a solver that finds no point meeting it
      // means no jump within the drive limits reaches that apex.
      const bool infeasible = r.coarse.status.find("infeasible") != std::string::npos;
      std::cout << "takeoff: " << (infeasible ? "infeasible" : "not solved") << ": no jump within the limits found that reaches an apex tip height of "
                << s.target_apex_tip_height_m << " m (" << r.coarse.status << "); nothing written\n";
      return infeasible ? 3 : 1;
    }
    throw std::runtime_error("coarse take-off problem not solved: " + r.coarse.status);
  }
  if (!o.no_refine && !r.refined.converged)
    throw std::runtime_error("refined take-off problem not solved: " + r.refined.status);

  offline_opt::TakeoffOcp refined_ocp(m, s, r.refined.trajectory.stance_intervals,
                                      r.refined.trajectory.intervals() - r.refined.trajectory.stance_intervals,
                                      s.refined_dt_s);
  const offline_opt::TakeoffAnalysis a = offline_opt::analyse_takeoff(m, refined_ocp, r.refined);
  // A table must meet the limits at its nodes: refused before anything is written.
  if (table)
    if (const std::string why = offline_opt::table_refusal(a); !why.empty())
      throw std::runtime_error("--table " + o.table + ": refused, " + why + "; nothing written");

  write_nodes_csv(coarse_csv.stream(), m, r.coarse.trajectory);
  write_nodes_csv(refined_csv.stream(), m, r.refined.trajectory);
  refined_csv.close();  // the plot reads it

  nlohmann::ordered_json j;
  j["apex_tip_height_m"] = a.apex_tip_height_m;
  j["apex_hip_to_tip_m"] = a.apex_hip_to_tip_m;
  j["apex_com_height_m"] = a.apex_com_height_m;
  j["takeoff_com_velocity_mps"] = a.takeoff_com_velocity_mps;
  j["impact_velocity_mps"] = a.impact_velocity_mps;
  j["stance_duration_s"] = a.stance_duration_s;
  j["flight_duration_s"] = a.flight_duration_s;
  j["peak_iq_a"] = a.peak_iq_a;
  j["peak_torque_nm"] = a.peak_torque_nm;
  j["peak_speed_radps"] = a.peak_speed_radps;
  j["max_constraint_violation"] = a.max_constraint_violation;
  j["max_limit_violation"] = a.max_limit_violation;
  j["battery_energy_drawn_j"] = a.battery_energy_drawn_j;
  j["target_apex_tip_height_m"] = s.targets_height() ? nlohmann::ordered_json(s.target_apex_tip_height_m) : nullptr;
  j["refined_nodes"] = r.refined.trajectory.intervals() + 1;
  j["refined_flight_step_s"] = r.refined.trajectory.dt_flight_s;
  j["table_samples"] = offline_opt::thrust_table_samples(r.refined.trajectory).intervals() + 1;
  j["iterations"] = {{"coarse", r.coarse.iterations}, {"refined", r.refined.iterations}};
  j["solve_time_s"] = {{"coarse", r.coarse.solve_time_s}, {"refined", r.refined.solve_time_s},
                       {"total", r.coarse.solve_time_s + r.refined.solve_time_s}};
  j["max_guide_force_residual_n"] = a.max_guide_force_residual_n;
  j["max_iq_between_nodes_a"] = a.max_iq_between_nodes_a;
  j["max_speed_between_nodes_radps"] = a.max_speed_between_nodes_radps;
  j["max_stance_tip_speed_mps"] = a.max_stance_tip_speed_mps;
  j["max_stance_tip_offset_m"] = a.max_stance_tip_offset_m;
  // The foot placement the landing must match (the pairing check computes it from the
  // table's first sample, the start pose, with model/'s kinematics).
  j["stance_tip_x_from_hip_m"] =
      offline_opt::node_quantities<double>(m, m.config.friction_coefficient, r.refined.trajectory.x[0])[offline_opt::kTipXFromHip];
  j["resimulated_apex_tip_height_m"] = a.resimulated_apex_tip_height_m;
  j["solver"] = o.solver;
  j["refine_solver"] = o.refine_solver;
  j["coarse_status"] = r.coarse.status;
  j["refined_status"] = r.refined.status;
  json.stream() << j.dump(2) << "\n";

  // Each joint's own limits, as "HIP,KNEE".
  auto per_joint = [&](double (*limit)(const model::Model&, int)) {
    return std::to_string(limit(m, 0)) + "," + std::to_string(limit(m, 1));
  };
  cli::run_plot_script("plot_takeoff.py", {refined_csv.temporary_path(), plot.temporary_path(),
                                           per_joint(model::speed_limit_rad_per_s),
                                           std::to_string(s.speed_limit_rad_per_s),
                                           per_joint(model::current_limit_a), per_joint(model::torque_limit_nm),
                                           o.no_refine ? "Take-off trajectory (coarse optimum re-sampled at 1 kHz, not re-solved)"
                                                       : "Take-off trajectory (refined, 1 kHz nodes)"},
                       "--out " + dir + "takeoff.png");
  if (table) {
    const offline_opt::TableProvenanceInfo prov{model::leg_config_hash(model::load_leg_config(o.config)),
                                                offline_opt::takeoff_settings_hash(s), o.solver, solver_settings(o, s),
                                                o.commit};
    table->stream() << offline_opt::thrust_table_source(o.table, m, r.refined.trajectory, a, prov);
  }
  cli::commit_all({&coarse_csv, &refined_csv, &plot, &json, table.get()});
  if (table) {
    // The index lists the thrust_*.cpp of the directory: made once the table is in it.
    cli::OutputFile index("--table-dir", o.table_dir + "/index.cpp");
    index.stream() << offline_opt::thrust_table_index_source(o.table_dir);
    index.commit();
    std::cout << "takeoff: wrote table " << o.table_dir << "/thrust_" << o.table << ".cpp and the index\n";
  }
  std::cout << "takeoff: apex tip height " << a.apex_tip_height_m << " m, peak |i_q| " << a.peak_iq_a << " A, "
            << r.refined.trajectory.intervals() + 1 << " refined nodes, iterations " << r.coarse.iterations << " + "
            << r.refined.iterations << ", " << r.coarse.solve_time_s + r.refined.solve_time_s << " s\n"
            << "takeoff: wrote " << dir << "takeoff_{coarse,refined}.csv, " << dir << "takeoff.png, " << o.json << "\n";
  return 0;
}

}  // namespace

Command add_takeoff_command(CLI::App& app) {
  auto o = std::make_shared<TakeoffOptions>();
  CLI::App* c = app.add_subcommand("takeoff", "Highest jump within the drive limits (paper problem 21)");
  cli::input_file(c->add_option("--config", o->config, "Leg config (YAML)"))->required();
  cli::input_file(c->add_option("--problem", o->problem, "Take-off problem settings (YAML)"))->required();
  c->add_option("--out", o->out_dir, "Directory for the node CSVs and the plot")->required();
  cli::output_file(c->add_option("--json", o->json, "Summary JSON"))->required();
  c->add_option("--solver", o->solver, "ip (ours: interior point), sqp (ours: SQP with inner QPs) or ipopt")
      ->check(CLI::IsMember({"ip", "sqp", "ipopt"}));
  c->add_option("--apex-tip-height", o->apex_tip_height,
                "Family of jumps: reach exactly this apex tip height [m] with the least battery energy");
  c->add_option("--table", o->table, "Also write the compiled thrust table NAME (trajectories/generated/thrust_NAME.cpp)");
  c->add_option("--table-dir", o->table_dir, "Directory of the generated tables")->capture_default_str();
  c->add_option("--commit", o->commit, "Generating commit recorded in the table's provenance (with --table)");
  c->add_option("--refine-solver", o->refine_solver, "Solver of the refined problem (default: the --solver)")
      ->check(CLI::IsMember({"ip", "sqp", "ipopt"}));
  c->add_flag("--no-refine", o->no_refine,
              "Skip the refined solve: the summary and the table are the coarse optimum re-sampled at the refined step");
  c->add_flag("--quiet", o->quiet, "No iteration log");
  auto index_dir = std::make_shared<std::string>();
  CLI::App* ic = app.add_subcommand("thrust-index", "Regenerate the index of the compiled thrust tables (after make tables)");
  ic->add_option("--table-dir", *index_dir, "Directory of the generated tables (trajectories/generated)")->required();
  return [o, c, ic, index_dir]() {
    if (c->parsed()) {
      // The refined problem is solved by the coarse problem's solver unless asked otherwise.
      if (o->refine_solver.empty()) o->refine_solver = o->solver;
      // Both only say where and how the table is written: without --table they would be ignored.
      for (const char* flag : {"--commit", "--table-dir"})
        if (o->table.empty() && c->count(flag) > 0)
          throw cli::UsageError(std::string(flag) + ": only with --table NAME (no thrust table is written without it)");
      return run_takeoff(*o);
    }
    if (ic->parsed()) {
      if (!std::filesystem::is_directory(*index_dir)) throw cli::UsageError("--table-dir: no such directory: " + *index_dir);
      cli::OutputFile index("--table-dir", *index_dir + "/index.cpp");
      index.stream() << offline_opt::thrust_table_index_source(*index_dir);
      index.commit();
      return 0;
    }
    return -1;
  };
}

}  // namespace springbok::offline_opt_tool
