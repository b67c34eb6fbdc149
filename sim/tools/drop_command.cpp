// leg_sim drop and drop-sweep: dropdown tests of the leg (docs/sim.md).
//   leg_sim drop --config config/awesome_leg.yaml --height 0.5 --q-landing 0.6,0.6
//                --kp 300,300 --kd 10,10 [--duration 2] [--json F] [--csv F] [--plot F.png]
//   leg_sim drop --config config/awesome_leg.yaml --height 0.3716 --landing optimized|baseline
//   leg_sim drop-sweep --config config/awesome_leg.yaml --out-dir DIR [--height 0.5]
// Every input is checked before anything runs or is written; outputs appear only
// complete (springbok::cli::OutputFile).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "springbok/cli/cli.hpp"
#include "springbok/model/impact.hpp"
#include "springbok/sim/drop.hpp"
#include "springbok/trajectories/stance_placement.hpp"

namespace springbok::sim_tool {
namespace {

using springbok::cli::UsageError;
namespace model = springbok::model;

struct DropOptions {
  Common common;
  std::string height, q_landing, kp, kd, duration = "2.0", json_path, csv_path, plot_path, landing;
};
struct SweepOptions {
  Common common;
  std::string height = "0.5", duration = "2.0", out_dir;
  bool include_optimized = false;
};

nlohmann::json summary_json(const sim::DropSummary& s) {
  nlohmann::json j;
  j["touchdown_time_s"] = s.touchdown_time_s;
  j["closed_form_touchdown_time_s"] = s.closed_form_touchdown_time_s;
  j["touchdown_time_error_s"] = s.touchdown_time_s - s.closed_form_touchdown_time_s;
  j["impact_velocity_mps"] = s.impact_velocity_mps;
  j["closed_form_impact_velocity_mps"] = s.closed_form_impact_velocity_mps;
  j["impact_velocity_error_mps"] = s.impact_velocity_mps - s.closed_form_impact_velocity_mps;
  j["impulse_ns"] = s.impulse_normal_ns;
  j["impulse_tangential_ns"] = s.impulse_tangential_ns;
  j["sliding_at_impact"] = s.sliding_at_impact;
  j["energy_lost_at_impact_j"] = s.energy_lost_at_impact_j;
  j["peak_normal_force_n"] = s.peak_normal_force_n;
  j["regen_energy_j"] = s.regen_energy_j;
  j["net_battery_energy_j"] = s.net_battery_energy_j;
  j["copper_loss_j"] = s.copper_loss_j;
  j["friction_loss_j"] = s.friction_loss_j;
  j["max_abs_iq_a"] = s.max_abs_iq_a;
  j["end_stop_hits"] = s.end_stop_hits;
  j["touchdowns"] = s.touchdowns;
  j["settled"] = s.settled;
  j["final_hip_height_m"] = s.final_hip_height_m;
  j["end_time_s"] = s.end_time_s;
  j["termination"] = s.termination;
  return j;
}

/// What the issue calls a landing that succeeds: one touchdown, no slip (at the impact or
/// after it), no lift-off, no end stop, neither knee nor hip on the ground, settled.
/// Also where the foot is (the foot placement: it must stay where it touched down): the
/// tip's x relative to the hip at the touchdown, at the end, and its largest distance
/// from the touchdown x over the logged ground contact after it.
void add_landing_outcome(const model::Model& m, const sim::RunResult& r, const sim::DropSummary& s,
                         nlohmann::json& j) {
  int slips = 0, liftoffs = 0, ground = 0;
  for (const sim::Event& e : r.events) {
    slips += e.kind == sim::EventKind::kSlip || e.kind == sim::EventKind::kSlideReversal;
    liftoffs += e.kind == sim::EventKind::kLiftoff;
    ground += e.kind == sim::EventKind::kKneeGround || e.kind == sim::EventKind::kHipGround;
  }
  auto tip_x_from_hip = [&m](const model::Vec3& q) {
    const double joints[2] = {q[1], q[2]};
    return trajectories::tip_x_from_hip_m(m, joints);
  };
  if (const sim::Event* td = r.first(sim::EventKind::kTouchdown)) {
    const double x0 = tip_x_from_hip(td->q);
    double drift = 0.0;
    for (const sim::LogRow& row : r.log)
      if (row.time_s >= td->time_s && row.phase != sim::Phase::kFlight)
        drift = std::max(drift, std::abs(tip_x_from_hip(row.q) - x0));
    j["touchdown_tip_x_from_hip_m"] = x0;
    j["final_tip_x_from_hip_m"] = tip_x_from_hip(r.final_state.q);
    j["max_tip_x_drift_m"] = drift;
  }
  j["slips"] = slips;
  j["liftoffs"] = liftoffs;
  j["knee_or_hip_on_ground"] = ground > 0;
  j["landed"] = s.touchdowns == 1 && !s.sliding_at_impact && slips == 0 && liftoffs == 0 && s.end_stop_hits == 0 &&
                ground == 0 && s.settled;
}

std::string temp_csv_path() {
  char tmpl[] = "/tmp/leg_sim_XXXXXX.csv";
  const int fd = mkstemps(tmpl, 4);
  if (fd < 0) throw std::runtime_error("cannot create a temporary file in /tmp");
  close(fd);
  return tmpl;
}

/// `--landing optimized|baseline` for a drop: the gains at the free-fall impact velocity.
/// `flag`: the user's flag, named in errors.
void set_landing(const std::string& which, const model::LegConfig& leg, sim::DropSpec& spec, const std::string& flag) {
  const trajectories::LandingGains g = landing_gains(which, leg, std::sqrt(2.0 * leg.gravity_mps2 * spec.height_m), flag);
  for (int j = 0; j < 2; ++j) {
    spec.q_landing_rad[j] = g.q_landing_rad[j];
    spec.kp_nm_per_rad[j] = g.kp_nm_per_rad[j];
    spec.kd_nm_s_per_rad[j] = g.kd_nm_s_per_rad[j];
  }
}

int run_drop_command(const Common& common, const std::string& height_s, const std::string& q_s, const std::string& kp_s,
                     const std::string& kd_s, const std::string& duration_s, const std::string& json_path,
                     const std::string& csv_path, const std::string& plot_path, const std::string& landing) {
  // 1. Everything checked before anything runs or is written.
  if (!json_path.empty()) springbok::cli::require_writable_output("--json", json_path);
  if (!csv_path.empty()) springbok::cli::require_writable_output("--csv", csv_path);
  if (!plot_path.empty()) springbok::cli::require_writable_output("--plot", plot_path);
  const Loaded l = load(common);
  sim::DropSpec spec;
  spec.height_m = number_flag("--height", height_s, 0.0, 5.0, true, "m (tip above the ground)");
  const auto& jh = l.leg.joints[0];
  const auto& jk = l.leg.joints[1];
  if (landing.empty()) {
    if (q_s.empty() || kp_s.empty() || kd_s.empty())
      throw UsageError("drop: give --q-landing, --kp and --kd, or --landing optimized|baseline");
    spec.q_landing_rad = pair_flag("--q-landing", q_s, {jh.position_min_rad, jk.position_min_rad},
                                   {jh.position_max_rad, jk.position_max_rad}, "rad (the joint limits)");
    spec.kp_nm_per_rad = pair_flag("--kp", kp_s, {0, 0}, {10000, 10000}, "Nm/rad");
    spec.kd_nm_s_per_rad = pair_flag("--kd", kd_s, {0, 0}, {1000, 1000}, "Nm s/rad");
  } else {
    if (!q_s.empty() || !kp_s.empty() || !kd_s.empty())
      throw UsageError("--landing " + landing + ": sets q_landing, Kp and Kd itself; drop --q-landing, --kp, --kd");
    set_landing(landing, l.leg, spec, "--landing " + landing);
  }
  spec.duration_s = number_flag("--duration", duration_s, 0.0, 60.0, true, "s");

  // 2. Open outputs (temporary names), run, commit.
  std::unique_ptr<springbok::cli::OutputFile> json_out, csv_out, plot_out;
  if (!json_path.empty()) json_out = std::make_unique<springbok::cli::OutputFile>("--json", json_path);
  if (!csv_path.empty()) csv_out = std::make_unique<springbok::cli::OutputFile>("--csv", csv_path);
  if (!plot_path.empty()) plot_out = std::make_unique<springbok::cli::OutputFile>("--plot", plot_path);

  sim::LegSimulator simulator(l.leg, l.sim);
  const sim::RunResult r = sim::run_drop(simulator, spec);
  if (r.termination == sim::Termination::kIntegratorFailure) throw std::runtime_error("integration failed: " + r.message);
  const sim::DropSummary s = sim::summarize_drop(simulator.model(), spec, r);
  nlohmann::json j = summary_json(s);
  add_landing_outcome(simulator.model(), r, s, j);
  j["config"] = common.config;
  j["sim_config"] = common.sim_config;
  j["height_m"] = spec.height_m;
  j["q_landing_rad"] = spec.q_landing_rad;
  j["kp_nm_per_rad"] = spec.kp_nm_per_rad;
  j["kd_nm_s_per_rad"] = spec.kd_nm_s_per_rad;
  j["landing"] = landing.empty() ? "manual" : landing;
  j["impact_map"] = sim::to_string(l.sim.contact.impact_map);
  j["contact_model"] = sim::to_string(l.sim.contact.model);
  j["integrator"] = {{"steps", r.stats.steps}, {"rhs_evals", r.stats.rhs_evals}, {"root_evals", r.stats.root_evals},
                     {"reinits", r.stats.reinits}, {"projections", r.stats.projections},
                     {"current_limit_switches", r.stats.current_limit_switches}};
  j["energy_balance"] = {
      {"mechanical_loss_j", r.initial_mechanical_energy_j - r.final_mechanical_energy_j},
      {"accounted_j", r.energy.battery_net_j + r.energy.copper_j + r.energy.friction_j - r.energy.contact_work_j +
                          r.energy.impact_loss_j + r.energy.projection_loss_j}};

  std::cout << j.dump(2) << "\n";
  if (json_out) json_out->stream() << j.dump(2) << "\n";
  if (csv_out) sim::write_csv(csv_out->stream(), r);
  if (plot_out) {
    std::string csv_for_plot;
    std::string tmp;
    if (csv_out) {
      csv_out->stream().flush();
      csv_for_plot = csv_out->temporary_path();
    } else {
      tmp = temp_csv_path();
      std::ofstream f(tmp);
      sim::write_csv(f, r);
      csv_for_plot = tmp;
    }
    plot_out->stream().close();
    std::ostringstream title;
    title << "drop " << spec.height_m << " m, q_landing [" << spec.q_landing_rad[0] << ", " << spec.q_landing_rad[1]
          << "], kp [" << spec.kp_nm_per_rad[0] << ", " << spec.kp_nm_per_rad[1] << "], kd [" << spec.kd_nm_s_per_rad[0]
          << ", " << spec.kd_nm_s_per_rad[1] << "]";
    try {
      springbok::cli::run_plot_script("plot_drop.py", {csv_for_plot, plot_out->temporary_path(), title.str()},
                                      "--plot " + plot_path);
    } catch (...) {
      if (!tmp.empty()) std::remove(tmp.c_str());
      throw;
    }
    if (!tmp.empty()) std::remove(tmp.c_str());
  }
  springbok::cli::commit_all({json_out.get(), csv_out.get(), plot_out.get()});
  return 0;
}

int run_sweep_command(const Common& common, const std::string& height_s, const std::string& duration_s,
                      const std::string& out_dir, bool include_optimized) {
  struct stat st{};
  if (stat(out_dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw UsageError("--out-dir: expected an existing directory, got '" + out_dir + "'");
  const Loaded l = load(common);
  const double height = number_flag("--height", height_s, 0.0, 5.0, true, "m (tip above the ground)");
  const double duration = number_flag("--duration", duration_s, 0.0, 60.0, true, "s");
  const std::string dir = out_dir + "/";
  springbok::cli::OutputFile fig6_csv("--out-dir", dir + "fig6_table.csv"), fig7_csv("--out-dir", dir + "fig7_table.csv");
  springbok::cli::OutputFile series("--out-dir", dir + "drop_sweep_timeseries.csv");
  springbok::cli::OutputFile json_out("--out-dir", dir + "drop_sweep.json");
  springbok::cli::OutputFile fig6_png("--out-dir", dir + "fig6_regen.png"), fig7_png("--out-dir", dir + "fig7_regen.png");

  sim::LegSimulator simulator(l.leg, l.sim);
  series.stream() << "study,case,time_s,regen_energy_j,net_battery_energy_j,hip_height_m,phase\n";
  nlohmann::json all;
  const char* header =
      "case,q_hip_rad,q_knee_rad,kp_hip,kp_knee,kd_hip,kd_knee,impact_ratio_vertical_nss_per_m,impulse_ns,"
      "energy_lost_at_impact_j,sliding_at_impact,peak_normal_force_n,regen_energy_j,net_battery_energy_j,copper_loss_j,"
      "max_abs_iq_a,end_stop_hits,settled,final_hip_height_m,termination\n";
  auto study = [&](const char* name, const std::vector<sim::DropCase>& cases, springbok::cli::OutputFile& table) {
    table.stream() << header;
    std::printf("\n%s (drop from %.3f m)\n%-22s %11s %11s %11s %9s %9s %9s %8s %s\n", name, height, "case", "impulse_Ns",
                "E_impact_J", "regen_J", "net_J", "Fn_pk_N", "iq_pk_A", "settled", "termination");
    for (const sim::DropCase& c : cases) {
      const sim::RunResult r = sim::run_drop(simulator, c.spec);
      if (r.termination == sim::Termination::kIntegratorFailure)
        throw std::runtime_error(c.name + ": integration failed: " + r.message);
      const sim::DropSummary s = sim::summarize_drop(simulator.model(), c.spec, r);
      const double rho = model::impact_ratio_vertical_impulse(simulator.model(), c.spec.q_landing_rad[0], c.spec.q_landing_rad[1]);
      char line[1024];
      std::snprintf(line, sizeof line, "%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.9g,%.9g,%.9g,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d,%.9g,%s\n",
                    c.name.c_str(), c.spec.q_landing_rad[0], c.spec.q_landing_rad[1], c.spec.kp_nm_per_rad[0],
                    c.spec.kp_nm_per_rad[1], c.spec.kd_nm_s_per_rad[0], c.spec.kd_nm_s_per_rad[1], rho, s.impulse_normal_ns,
                    s.energy_lost_at_impact_j, s.sliding_at_impact ? 1 : 0, s.peak_normal_force_n, s.regen_energy_j,
                    s.net_battery_energy_j, s.copper_loss_j, s.max_abs_iq_a, s.end_stop_hits, s.settled ? 1 : 0,
                    s.final_hip_height_m, s.termination.c_str());
      table.stream() << line;
      std::printf("%-22s %11.4f %11.4f %11.4f %9.3f %9.1f %9.2f %8s %s\n", c.name.c_str(), s.impulse_normal_ns,
                  s.energy_lost_at_impact_j, s.regen_energy_j, s.net_battery_energy_j, s.peak_normal_force_n,
                  s.max_abs_iq_a, s.settled ? "yes" : "no", s.termination.c_str());
      for (const sim::LogRow& w : r.log) {
        if (w.event >= 0) continue;
        std::snprintf(line, sizeof line, "%s,%s,%.9g,%.9g,%.9g,%.9g,%d\n", name, c.name.c_str(), w.time_s, w.energy.regen_j,
                      w.energy.battery_net_j, w.q[0], static_cast<int>(w.phase));
        series.stream() << line;
      }
      nlohmann::json j = summary_json(s);
      add_landing_outcome(simulator.model(), r, s, j);
      j["case"] = c.name;
      j["q_landing_rad"] = c.spec.q_landing_rad;
      j["kp_nm_per_rad"] = c.spec.kp_nm_per_rad;
      j["kd_nm_s_per_rad"] = c.spec.kd_nm_s_per_rad;
      j["impact_ratio_vertical_nss_per_m"] = rho;
      all[name].push_back(j);
    }
  };
  std::vector<sim::DropCase> fig6 = sim::fig6_cases(height, duration), fig7 = sim::fig7_cases(height, duration);
  if (include_optimized) {
    // The optimised landing (landing table at this drop's impact velocity) as one more row.
    sim::DropCase opt;
    opt.name = "optimized";
    opt.spec.height_m = height;
    opt.spec.duration_s = duration;
    set_landing("optimized", l.leg, opt.spec, "--include-optimized");
    fig6.push_back(opt);
    fig7.push_back(opt);
  }
  study("fig6", fig6, fig6_csv);
  study("fig7", fig7, fig7_csv);
  all["height_m"] = height;
  all["impact_map"] = sim::to_string(l.sim.contact.impact_map);
  json_out.stream() << all.dump(2) << "\n";
  series.stream().flush();
  fig6_png.stream().close();
  fig7_png.stream().close();
  springbok::cli::run_plot_script("plot_drop_sweep.py",
                                  {series.temporary_path(), fig6_png.temporary_path(), fig7_png.temporary_path()},
                                  "--out-dir " + dir + "fig{6,7}_regen.png");
  springbok::cli::commit_all({&fig6_csv, &fig7_csv, &series, &json_out, &fig6_png, &fig7_png});
  std::printf("\nwrote %s{fig6_table.csv, fig7_table.csv, drop_sweep_timeseries.csv, drop_sweep.json, fig6_regen.png, fig7_regen.png}\n",
              dir.c_str());
  return 0;
}

}  // namespace

Command add_drop_command(CLI::App& app) {
  auto o = std::make_shared<DropOptions>();
  CLI::App* drop = app.add_subcommand("drop", "drop the leg once and report impact, braking and battery energy");
  add_common(drop, o->common);
  drop->add_option("--height", o->height, "tip height above the ground at release [m], in (0, 5]")->required();
  drop->add_option("--q-landing", o->q_landing, "landing configuration 'hip,knee' [rad], within the joint limits");
  drop->add_option("--kp", o->kp, "joint stiffness 'hip,knee' [Nm/rad], >= 0");
  drop->add_option("--kd", o->kd, "joint damping 'hip,knee' [Nm s/rad], >= 0");
  CLI::Option* landing = add_landing_flag(drop, o->landing);
  landing->description(landing->get_description() + "; instead of --q-landing/--kp/--kd");
  drop->add_option("--duration", o->duration, "simulated time at most [s], in (0, 60]")->capture_default_str();
  cli::output_file(drop->add_option("--json", o->json_path, "summary JSON"));
  cli::output_file(drop->add_option("--csv", o->csv_path, "log CSV"));
  cli::output_file(drop->add_option("--plot", o->plot_path, "plot PNG"));
  return [o, drop]() -> int {
    if (!drop->parsed()) return -1;
    return run_drop_command(o->common, o->height, o->q_landing, o->kp, o->kd, o->duration, o->json_path, o->csv_path,
                            o->plot_path, o->landing);
  };
}

Command add_drop_sweep_command(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* sweep = app.add_subcommand("drop-sweep", "the paper's Fig. 6 and Fig. 7 dropdown studies");
  add_common(sweep, o->common);
  sweep->add_option("--height", o->height, "tip height above the ground at release [m]")->capture_default_str();
  sweep->add_option("--duration", o->duration, "simulated time per drop at most [s]")->capture_default_str();
  sweep->add_option("--out-dir", o->out_dir, "directory for the tables and plots")->required();
  sweep->add_flag("--include-optimized", o->include_optimized, "add the optimised landing (landing table) to both studies");
  return [o, sweep]() -> int {
    if (!sweep->parsed()) return -1;
    return run_sweep_command(o->common, o->height, o->duration, o->out_dir, o->include_optimized);
  };
}

}  // namespace springbok::sim_tool
