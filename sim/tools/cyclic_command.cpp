// leg_sim cyclic: the executive in the loop, N jumps (paper Sec. IV-D, Fig. 11;
// docs/cyclic.md).
//   leg_sim cyclic --config config/awesome_leg.yaml --jumps 15 [--landing optimized|baseline]
//                  [--compare] [--json F] [--plot F.png] [--csv F] [--log-dir DIR]
// --compare runs the optimised and the baseline landing and reports the ratio of
// their regenerated energies. Every input is checked before anything runs.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sys/stat.h>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "springbok/cli/cli.hpp"
#include "springbok/fsm/executive_config.hpp"
#include "springbok/fsm/transitions.hpp"
#include "springbok/sim/cyclic.hpp"

namespace springbok::sim_tool {
namespace {

using springbok::cli::UsageError;

struct CyclicOptions {
  Common common;
  ExecutiveFlags executive;
  std::string jumps = "15", landing = "optimized", json_path, plot_path, csv_path, log_dir;
  bool compare = false, quiet = false;
};

nlohmann::ordered_json run_json(const sim::CyclicResult& r) {
  nlohmann::ordered_json j;
  std::vector<double> delay_ms, regen, apex, cycle, metered, impact;
  std::vector<int> bounces, hops;
  for (const sim::JumpRecord& k : r.jumps) {
    delay_ms.push_back(k.detection_delay_s >= 0 ? 1e3 * k.detection_delay_s : -1.0);
    regen.push_back(k.regen_energy_j);
    apex.push_back(k.apex_tip_height_m);
    cycle.push_back(k.cycle_regen_energy_j);
    metered.push_back(k.metered_landing_regen_j);
    impact.push_back(k.impact_velocity_true_mps);
    bounces.push_back(k.bounces);
    hops.push_back(k.hops);
  }
  j["jumps_completed"] = r.jumps_completed;
  j["faults"] = r.faults;
  j["touchdown_detection_delay_ms"] = delay_ms;
  j["regen_energy_j"] = regen;
  j["total_regen_energy_j"] = r.total_regen_energy_j;
  j["apex_tip_height_m"] = apex;
  j["planned_apex_tip_height_m"] = r.jumps.empty() ? 0.0 : r.jumps[0].planned_apex_tip_height_m;
  j["impact_velocity_mps"] = impact;
  j["cycle_regen_energy_j"] = cycle;
  j["metered_landing_regen_energy_j"] = metered;
  j["bounces"] = bounces;
  j["hops"] = hops;
  j["false_touchdown_detections"] = r.false_touchdown_detections;
  j["false_liftoff_detections"] = r.false_liftoff_detections;
  j["missed_touchdowns"] = r.missed_touchdowns;
  j["end_stop_hits"] = r.end_stop_hits;
  j["thrust_aborts"] = r.thrust_aborts;
  j["false_thrust_aborts"] = r.false_thrust_aborts;
  j["foot_hops"] = r.foot_hops;
  j["foot_placement_timeouts"] = r.foot_placement_timeouts;
  j["abort_true_min_force_n"] = r.abort_true_min_force_n;
  j["max_tip_depth_in_flight_m"] = r.max_tip_depth_in_flight_m;
  j["speed_limit_violations"] = r.speed_limit_violations;
  j["max_joint_speed_rad_per_s"] = r.max_joint_speed_rad_per_s;
  j["fell"] = r.fell;
  j["simulator_failure"] = r.simulator_failure;
  j["fault_latched_and_damped"] = r.fault_latched_and_damped;
  j["termination"] = r.termination;
  j["run_regen_energy_j"] = r.run_regen_energy_j;
  j["simulated_s"] = r.simulated_s;
  j["wall_time_s"] = r.wall_time_s;
  j["cpu_time_s"] = r.cpu_time_s;
  const sim::IntegratorStats& st = r.run.stats;
  j["integrator"] = {{"steps", st.steps}, {"rhs_evals", st.rhs_evals}, {"root_evals", st.root_evals},
                     {"restarts", st.reinits}, {"projections", st.projections}};
  return j;
}

void print_run(const sim::CyclicResult& r, int jumps) {
  double max_delay = 0, min_delay = 1e300, max_apex_err = 0;
  for (const sim::JumpRecord& k : r.jumps) {
    max_delay = std::max(max_delay, k.detection_delay_s);
    if (k.detection_delay_s >= 0) min_delay = std::min(min_delay, k.detection_delay_s);
    if (k.planned_apex_tip_height_m > 0 && !k.aborted)
      max_apex_err = std::max(max_apex_err, std::abs(k.apex_tip_height_m / k.planned_apex_tip_height_m - 1.0));
  }
  if (min_delay > max_delay) min_delay = 0;
  std::printf("%-9s  jumps %2u/%-2d  regen %7.3f J  touchdown delay %.1f-%.1f ms  apex error max %4.1f %%  "
              "faults %zu  aborts %d  foot hops %u (%u timed out)  false detections %d  end stops %d  "
              "rows above the rated speed %d (max %.2f rad/s)  "
              "(%.1f s simulated in %.1f s)\n",
              r.landing.c_str(), r.jumps_completed, jumps, r.total_regen_energy_j, 1e3 * min_delay, 1e3 * max_delay,
              100 * max_apex_err,
              r.faults.size(), r.thrust_aborts, r.foot_hops, r.foot_placement_timeouts,
              r.false_touchdown_detections + r.false_liftoff_detections, r.end_stop_hits,
              r.speed_limit_violations, r.max_joint_speed_rad_per_s, r.simulated_s, r.wall_time_s);
  for (const std::string& f : r.faults) std::printf("           fault: %s\n", f.c_str());
  if (r.fell) std::printf("           FELL (%s) with the executive not in Fault\n", r.termination.c_str());
  if (!r.simulator_failure.empty()) std::printf("           simulator failure: %s\n", r.simulator_failure.c_str());
}

int run_cyclic_command(const CyclicOptions& o) {
  if (!o.json_path.empty()) springbok::cli::require_writable_output("--json", o.json_path);
  if (!o.csv_path.empty()) springbok::cli::require_writable_output("--csv", o.csv_path);
  if (!o.plot_path.empty()) springbok::cli::require_writable_output("--plot", o.plot_path);
  if (!o.log_dir.empty()) {
    struct stat st{};
    if (stat(o.log_dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
      throw UsageError("--log-dir: expected an existing directory, got '" + o.log_dir + "'");
  }
  const int jumps = static_cast<int>(number_flag("--jumps", o.jumps, 1, 100, false, "jumps"));
  if (std::to_string(jumps) != o.jumps) throw UsageError("--jumps: expected a whole number in [1, 100], got " + o.jumps);
  const Loaded l = load(o.common);
  springbok::cli::require_input_file("--executive-config", o.executive.config);
  const fsm::ExecutiveConfig ecfg = fsm::load_executive_config(o.executive.config);
  const trajectories::ThrustTable& table = thrust_table_flag(o.executive, l.leg);

  std::vector<std::string> landings;
  if (o.compare) landings = {"optimized", "baseline"};
  else landings = {o.landing};
  if (landings[0] == "optimized") require_stance_placement(table, l.leg);
  // Every output's temporary is created now: an output that cannot be written is found
  // before the runs (access() alone passes for root on a read-only or virtual dir).
  std::unique_ptr<springbok::cli::OutputFile> json_out, csv_out, plot_out;
  if (!o.json_path.empty()) json_out = std::make_unique<springbok::cli::OutputFile>("--json", o.json_path);
  if (!o.csv_path.empty()) csv_out = std::make_unique<springbok::cli::OutputFile>("--csv", o.csv_path);
  if (!o.plot_path.empty()) plot_out = std::make_unique<springbok::cli::OutputFile>("--plot", o.plot_path);
  std::vector<std::unique_ptr<springbok::cli::OutputFile>> logs;  // per landing: simulator, executive
  if (!o.log_dir.empty())
    for (const std::string& which : landings) {
      logs.push_back(std::make_unique<springbok::cli::OutputFile>("--log-dir", o.log_dir + "/cyclic_" + which + "_sim.csv"));
      logs.push_back(std::make_unique<springbok::cli::OutputFile>("--log-dir", o.log_dir + "/cyclic_" + which + "_executive.csv"));
    }
  std::vector<sim::CyclicResult> results;
  // Progress over all the runs' jumps (--compare: 2 x --jumps), at most one line a second.
  springbok::cli::Progress progress("leg_sim cyclic", jumps * static_cast<int>(landings.size()), "jumps", o.quiet);
  for (const std::string& which : landings) {
    sim::CyclicSpec spec;
    const int before = static_cast<int>(results.size()) * jumps;
    spec.on_jump = [&progress, before](std::uint32_t done) { progress.report(before + static_cast<int>(done)); };
    spec.jumps = jumps;
    spec.landing = landing_mode(which);
    spec.keep_logs = !o.log_dir.empty();
    results.push_back(sim::run_cyclic(l.leg, l.sim, l.leg, ecfg, table, trajectories::landing_table(), spec));
  }

  nlohmann::ordered_json j;
  j["config"] = o.common.config;
  j["sim_config"] = o.common.sim_config;
  j["executive_config"] = o.executive.config;
  j["thrust_table"] = table.name;
  j["jumps"] = jumps;
  j["seed"] = l.sim.sensors.seed;
  for (const sim::CyclicResult& r : results) j[r.landing] = run_json(r);
  std::printf("leg_sim cyclic: %d jumps, thrust table '%s' (planned apex tip height %.4f m)\n", jumps, table.name,
              table.planned_apex_tip_height_m);
  for (const sim::CyclicResult& r : results) print_run(r, jumps);
  if (o.compare) {
    const double base = results[1].total_regen_energy_j;
    const double ratio = base > 0 ? results[0].total_regen_energy_j / base : 0.0;
    j["regen_ratio_optimized_over_baseline"] = ratio;
    // Per landing too: the mean over each run's completed jumps (when a run faults,
    // its total covers fewer landings than the other's and the totals' ratio misleads).
    auto mean_completed = [](const sim::CyclicResult& r) {
      double sum = 0;
      int n = 0;
      for (const sim::JumpRecord& k : r.jumps)
        if (k.completed) sum += k.regen_energy_j, ++n;
      return n ? sum / n : 0.0;
    };
    const double per_landing =
        mean_completed(results[1]) > 0 ? mean_completed(results[0]) / mean_completed(results[1]) : 0.0;
    j["regen_ratio_per_landing_optimized_over_baseline"] = per_landing;
    std::printf("regenerated energy, optimised over baseline landing: %.2f x in total, %.2f x per completed landing\n",
                ratio, per_landing);
  }

  std::vector<const sim::CyclicResult*> runs;
  for (const sim::CyclicResult& r : results) runs.push_back(&r);
  if (json_out) json_out->stream() << j.dump(2) << "\n";
  if (csv_out) sim::write_cyclic_csv(csv_out->stream(), runs);
  if (!o.log_dir.empty())
    for (std::size_t i = 0; i < results.size(); ++i) {
      sim::write_csv(logs[2 * i]->stream(), results[i].run);
      sim::write_executive_csv(logs[2 * i + 1]->stream(), results[i].ticks);
    }
  if (plot_out) {
    // The plot reads the per-jump table: from --csv when given, else a temporary one.
    std::unique_ptr<springbok::cli::OutputFile> tmp;
    std::string table_path;
    if (csv_out) {
      csv_out->stream().flush();
      table_path = csv_out->temporary_path();
    } else {
      tmp = std::make_unique<springbok::cli::OutputFile>("--plot", o.plot_path + ".jumps.csv");
      sim::write_cyclic_csv(tmp->stream(), runs);
      tmp->stream().flush();
      table_path = tmp->temporary_path();
    }
    plot_out->stream().close();
    springbok::cli::run_plot_script("plot_cyclic.py",
                                    {table_path, plot_out->temporary_path(), std::to_string(jumps) + " cyclic jumps, table '" +
                                                                                 table.name + "'"},
                                    "--plot " + o.plot_path);
  }
  std::vector<springbok::cli::OutputFile*> outputs{json_out.get(), csv_out.get(), plot_out.get()};
  for (const auto& f : logs) outputs.push_back(f.get());
  springbok::cli::commit_all(outputs);
  return 0;
}

}  // namespace

Command add_cyclic_command(CLI::App& app) {
  auto o = std::make_shared<CyclicOptions>();
  CLI::App* c = app.add_subcommand("cyclic", "the executive in the loop: N jumps, touchdown delays, regenerated energy");
  add_common(c, o->common);
  add_executive_flags(c, o->executive);
  c->add_option("--jumps", o->jumps, "jumps to run, in [1, 100]")->capture_default_str();
  CLI::Option* landing = add_landing_flag(c, o->landing)->capture_default_str();
  landing->description(landing->get_description() + "; not with --compare");
  c->add_flag("--compare", o->compare, "run both landings and report the ratio of their regenerated energies");
  cli::output_file(c->add_option("--json", o->json_path, "summary JSON (one object per run)"));
  cli::output_file(c->add_option("--csv", o->csv_path, "per-jump table CSV"));
  cli::output_file(c->add_option("--plot", o->plot_path, "paper Fig. 11 PNG: regenerated energy per jump and cumulative"));
  c->add_option("--log-dir", o->log_dir, "also write each run's simulator and executive logs (CSV) here");
  c->add_flag("--quiet", o->quiet, "no progress lines on stderr (completed jumps, at most one line a second)");
  return [o, c]() -> int {
    if (!c->parsed()) return -1;
    if (o->compare && c->count("--landing") > 0) throw UsageError("--compare runs both landings: drop --landing");
    return run_cyclic_command(*o);
  };
}

}  // namespace springbok::sim_tool
