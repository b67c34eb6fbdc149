// offline_opt takeoff: the paper's take-off optimisation (problem 21), coarse then
// refined at 1 kHz; node CSVs, a Fig. 9 plot and a summary JSON.
#include <filesystem>
#include <iomanip>
#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "springbok/cli/cli.hpp"
#include "springbok/model/actuator.hpp"
#include "springbok/offline_opt/takeoff_analysis.hpp"

namespace springbok::offline_opt_tool {

namespace {

struct TakeoffOptions {
  std::string config, problem, out_dir, json, solver = "sqp";
  bool quiet = false;
};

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

  const model::Model m = model::Model::from_config(model::load_leg_config(o.config));
  const offline_opt::TakeoffSettings s = offline_opt::load_takeoff_settings(o.problem);
  const auto solver = o.solver == "ipopt" ? offline_opt::SolverChoice::kIpopt : offline_opt::SolverChoice::kSqp;
  std::ostream* log = o.quiet ? nullptr : &std::cout;
  const offline_opt::TakeoffResult r = offline_opt::solve_takeoff(m, s, solver, log);
  if (!r.coarse.converged) throw std::runtime_error("coarse take-off problem not solved: " + r.coarse.status);
  if (!r.refined.converged) throw std::runtime_error("refined take-off problem not solved: " + r.refined.status);

  offline_opt::TakeoffOcp refined_ocp(m, s, r.refined.trajectory.stance_intervals,
                                      r.refined.trajectory.intervals() - r.refined.trajectory.stance_intervals,
                                      s.refined_dt_s);
  const offline_opt::TakeoffAnalysis a = offline_opt::analyse_takeoff(m, refined_ocp, r.refined);

  write_nodes_csv(coarse_csv.stream(), m, r.coarse.trajectory);
  write_nodes_csv(refined_csv.stream(), m, r.refined.trajectory);
  coarse_csv.commit();
  refined_csv.commit();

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
  j["refined_nodes"] = r.refined.trajectory.intervals() + 1;
  j["iterations"] = {{"coarse", r.coarse.iterations}, {"refined", r.refined.iterations}};
  j["solve_time_s"] = {{"coarse", r.coarse.solve_time_s}, {"refined", r.refined.solve_time_s},
                       {"total", r.coarse.solve_time_s + r.refined.solve_time_s}};
  j["max_guide_force_residual_n"] = a.max_guide_force_residual_n;
  j["max_iq_between_nodes_a"] = a.max_iq_between_nodes_a;
  j["max_speed_between_nodes_radps"] = a.max_speed_between_nodes_radps;
  j["resimulated_apex_tip_height_m"] = a.resimulated_apex_tip_height_m;
  j["solver"] = o.solver;
  json.stream() << j.dump(2) << "\n";

  cli::run_plot_script("plot_takeoff.py", {dir + "takeoff_refined.csv", plot.temporary_path(),
                                           std::to_string(model::speed_limit_rad_per_s(m, 0)),
                                           std::to_string(s.speed_limit_rad_per_s),
                                           std::to_string(model::current_limit_a(m, 0)),
                                           std::to_string(model::torque_limit_nm(m, 0))});
  plot.commit();
  json.commit();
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
  c->add_option("--config", o->config, "Leg config (YAML)")->required();
  c->add_option("--problem", o->problem, "Take-off problem settings (YAML)")->required();
  c->add_option("--out", o->out_dir, "Directory for the node CSVs and the plot")->required();
  c->add_option("--json", o->json, "Summary JSON")->required();
  c->add_option("--solver", o->solver, "sqp (ours) or ipopt")->check(CLI::IsMember({"sqp", "ipopt"}));
  c->add_flag("--quiet", o->quiet, "No iteration log");
  return [o, c]() { return c->parsed() ? run_takeoff(*o) : -1; };
}

}  // namespace springbok::offline_opt_tool
