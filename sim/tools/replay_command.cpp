// leg_sim replay: plays a compiled thrust table through the simulator's drive
// emulation and reports the apex the leg reaches against the planned one (docs/takeoff.md).
//   leg_sim replay --config config/awesome_leg.yaml --table max_height [--kp 3000,3000] [--kd 20,20]
//                  [--json F] [--csv F] [--check]
// Each 1 kHz tick sends the table's MIT command: position and velocity of the plan (at
// the middle of the tick the drive holds them for) with
// the joint impedance (the paper's Kp 3000 Nm/rad, Kd 20 Nm s/rad) plus the drive's
// torque command of the plan (drive_torque_ff_nm = Kt i_q / eta: the drive turns torque
// into current by Kt and the gear alone, so the link torque of the plan would leave the
// rotor inertia and the friction uncompensated).
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "springbok/cli/cli.hpp"
#include "springbok/model/actuator.hpp"
#include "springbok/model/config_hash.hpp"
#include "springbok/sim/leg_sim.hpp"
#include "springbok/trajectories/thrust_table.hpp"

namespace springbok::sim_tool {
namespace {

using springbok::cli::UsageError;

// The planned apex is met when the replayed one is within this fraction of it (issue 5).
constexpr double kApexTolerance = 0.05;
// After the table's last sample (the planned apex) the replay goes on holding the last
// pose this long, so a jump a little higher (a later apex) is still seen.
constexpr double kAfterTableS = 0.15;

struct ReplayOptions {
  Common common;
  std::string table, kp = "3000,3000", kd = "20,20", json_path, csv_path;
  bool check = false;
};

/// The plan over the tick that starts at sample k, then the last pose held at rest.
/// The drive holds a command for the whole tick, so the command is the plan at the
/// tick's middle: the samples' position and velocity advanced by half a tick and the
/// mean of the torque commands at both ends. Holding the samples themselves lags the
/// plan by half a tick on average, and at 15 rad/s the impedance then brakes with
/// Kp v dt / 2 = 3000 x 15 x 0.5e-3 ~ 22 Nm.
class TableController final : public sim::Controller {
 public:
  TableController(const trajectories::ThrustTable& t, std::array<double, 2> kp, std::array<double, 2> kd)
      : t_(t), kp_(kp), kd_(kd) {}
  sim::JointCommands step(const sim::SensorReadings& r) override {
    const long k = std::lround(r.time_s / t_.dt_s);
    const long last = t_.num_samples - 1;
    const trajectories::ThrustSample& s = t_.samples[std::clamp<long>(k, 0, last)];
    sim::JointCommands c{};
    if (k >= last) {
      for (int j = 0; j < 2; ++j) c[j] = sim::DriveCommand{s.q_rad[j], 0.0, kp_[j], kd_[j], 0.0};
      return c;
    }
    const trajectories::ThrustSample& n = t_.samples[k + 1];
    const double h = t_.dt_s / 2;
    for (int j = 0; j < 2; ++j) {
      const double accel = (n.v_rad_per_s[j] - s.v_rad_per_s[j]) / t_.dt_s;
      c[j] = sim::DriveCommand{s.q_rad[j] + h * s.v_rad_per_s[j] + h * h / 2 * accel, s.v_rad_per_s[j] + h * accel, kp_[j],
                               kd_[j], (s.drive_torque_ff_nm[j] + n.drive_torque_ff_nm[j]) / 2};
    }
    return c;
  }

 private:
  const trajectories::ThrustTable& t_;
  std::array<double, 2> kp_, kd_;
};

int run_replay(const ReplayOptions& o) {
  if (!o.json_path.empty()) springbok::cli::require_writable_output("--json", o.json_path);
  if (!o.csv_path.empty()) springbok::cli::require_writable_output("--csv", o.csv_path);
  const Loaded l = load(o.common);
  const trajectories::ThrustTable* table = trajectories::find_thrust_table(o.table);
  if (!table) {
    std::string names;
    for (const auto* t : trajectories::thrust_tables()) names += std::string(names.empty() ? "" : ", ") + t->name;
    throw UsageError("--table: no compiled thrust table '" + o.table + "' (compiled: " + (names.empty() ? "none" : names) + ")");
  }
  if (const std::string why = trajectories::check_table_leg(*table, model::leg_config_hash(l.leg)); !why.empty())
    throw UsageError("--table: " + why);
  const auto kp = pair_flag("--kp", o.kp, {0, 0}, {10000, 10000}, "Nm/rad");
  const auto kd = pair_flag("--kd", o.kd, {0, 0}, {1000, 1000}, "Nm s/rad");
  std::unique_ptr<springbok::cli::OutputFile> json_out, csv_out;
  if (!o.json_path.empty()) json_out = std::make_unique<springbok::cli::OutputFile>("--json", o.json_path);
  if (!o.csv_path.empty()) csv_out = std::make_unique<springbok::cli::OutputFile>("--csv", o.csv_path);

  sim::LegSimulator simulator(l.leg, l.sim);
  const model::Model& m = simulator.model();
  const trajectories::ThrustSample& s0 = table->samples[0];
  sim::LegState initial;
  initial.q = model::Vec3(s0.z_base_m, s0.q_rad[0], s0.q_rad[1]);
  model::Kinematics k0;
  model::forward_kinematics<double>(m, initial.q, initial.v, k0);
  initial.q[0] -= std::max(0.0, k0.tip[1]);  // the plan's tip is on the ground: round down so the run starts in stance
  TableController controller(*table, kp, kd);
  const double planned_end_s = (table->num_samples - 1) * table->dt_s;
  sim::RunOptions options;
  options.stop_when_settled = false;
  const sim::RunResult r = simulator.run(initial, controller, planned_end_s + kAfterTableS, options);
  if (r.termination == sim::Termination::kIntegratorFailure) throw std::runtime_error("integration failed: " + r.message);

  // The apex: the first logged instant in flight after lift-off where the CoM stops
  // rising; the tip height there is what the jump clears (the plan's apex is defined so).
  const sim::Event* liftoff = r.first(sim::EventKind::kLiftoff);
  double apex_time = -1, apex_tip = 0, apex_com = 0, max_tip = 0, prev_vz = 0;
  std::array<double, 2> peak_demand{};
  for (const sim::LogRow& row : r.log) {
    model::Kinematics k;
    model::forward_kinematics<double>(m, row.q, row.v, k);
    for (int j = 0; j < 2; ++j) {
      const auto& c = row.command[j];
      const double tau = c.kp_nm_per_rad * (c.position_rad - row.q[j + 1]) +
                         c.kd_nm_s_per_rad * (c.velocity_rad_per_s - row.v[j + 1]) + c.torque_ff_nm;
      peak_demand[j] = std::max(peak_demand[j], std::abs(model::current_for_torque(m, j, tau, 0.0, 0.0)));
    }
    if (!liftoff || row.time_s < liftoff->time_s || row.phase != sim::Phase::kFlight) continue;
    max_tip = std::max(max_tip, k.tip[1]);
    const double vz = (k.J_com * row.v)[1];
    if (apex_time < 0 && vz <= 0.0 && prev_vz > 0.0) apex_time = row.time_s, apex_tip = k.tip[1], apex_com = k.com[1];
    prev_vz = vz;
  }
  // The foot must stay stuck through the stance: a slip there is a plan the drives
  // cannot execute (the friction cone the table relies on was exceeded). The last tick
  // before the lift-off is apart: the normal force ramps to zero in it while the
  // tracking ripple does not, so the foot may slide for that fraction of a tick
  // whatever the margins (docs/takeoff.md); those slips are counted on their own.
  const double planned_liftoff_s = table->stance_samples * table->dt_s;
  const double stance_end_s = std::min(liftoff ? liftoff->time_s : planned_liftoff_s, planned_liftoff_s) - table->dt_s;
  int stance_slips = 0, liftoff_tick_slips = 0;
  double first_slip_s = -1;
  for (const sim::Event& e : r.events) {
    if (e.kind != sim::EventKind::kSlip || (liftoff && e.time_s >= liftoff->time_s)) continue;
    if (e.time_s >= stance_end_s) {
      ++liftoff_tick_slips;
    } else if (stance_slips++ == 0) {
      first_slip_s = e.time_s;
    }
  }
  const double planned = table->planned_apex_tip_height_m;
  const double error = apex_time < 0 ? 1.0 : (apex_tip - planned) / planned;
  const double peak_iq = r.max_abs_iq_a;
  const bool over_limit = peak_iq > std::min(model::current_limit_a(m, 0), model::current_limit_a(m, 1)) * (1 + 1e-9);
  const bool ok = apex_time >= 0 && std::abs(error) <= kApexTolerance && !over_limit && stance_slips == 0;

  nlohmann::ordered_json j;
  j["table"] = table->name;
  j["table_solver"] = table->provenance.solver;
  j["table_solver_settings"] = table->provenance.solver_settings;
  j["kp_nm_per_rad"] = kp;
  j["kd_nm_s_per_rad"] = kd;
  j["planned_apex_tip_height_m"] = planned;
  j["apex_tip_height_m"] = apex_tip;
  j["apex_error_fraction"] = error;
  j["apex_within_tolerance"] = apex_time >= 0 && std::abs(error) <= kApexTolerance;
  j["apex_tolerance_fraction"] = kApexTolerance;
  j["apex_com_height_m"] = apex_com;
  j["apex_time_s"] = apex_time;
  j["planned_apex_time_s"] = planned_end_s;
  j["max_tip_height_in_flight_m"] = max_tip;
  j["liftoff_time_s"] = liftoff ? liftoff->time_s : -1.0;
  j["planned_liftoff_time_s"] = planned_liftoff_s;
  j["stance_slips"] = stance_slips;
  j["first_slip_time_s"] = first_slip_s;
  j["liftoff_tick_slips"] = liftoff_tick_slips;
  j["peak_iq_a"] = peak_iq;
  j["current_limit_a"] = {model::current_limit_a(m, 0), model::current_limit_a(m, 1)};
  j["peak_iq_demand_a"] = peak_demand;  // before the drive's clamp, at the logged instants
  j["current_limit_switches"] = r.stats.current_limit_switches;
  j["end_stop_hits"] = r.end_stop_hits;
  j["termination"] = sim::to_string(r.termination);
  j["ok"] = ok;
  std::cout << j.dump(2) << "\n";
  if (json_out) json_out->stream() << j.dump(2) << "\n";
  if (csv_out) sim::write_csv(csv_out->stream(), r);
  springbok::cli::commit_all({json_out.get(), csv_out.get()});
  if (o.check && !ok) {
    const char* why = over_limit ? "drove a current over its limit"
                      : stance_slips > 0 ? "slipped in the stance"
                                         : "missed the planned apex";
    std::cerr << "replay: " << table->name << " " << why << " (apex " << apex_tip << " m vs planned " << planned
              << " m, " << stance_slips << " slips before lift-off)\n";
    return 1;
  }
  return 0;
}

}  // namespace

Command add_replay_command(CLI::App& app) {
  auto o = std::make_shared<ReplayOptions>();
  CLI::App* c = app.add_subcommand("replay", "Play a compiled thrust table through the drive emulation; apex vs plan");
  add_common(c, o->common);
  c->add_option("--table", o->table, "compiled thrust table name (trajectories::thrust_tables())")->required();
  c->add_option("--kp", o->kp, "joint impedance 'hip,knee' [Nm/rad]")->capture_default_str();
  c->add_option("--kd", o->kd, "joint damping 'hip,knee' [Nm s/rad]")->capture_default_str();
  cli::output_file(c->add_option("--json", o->json_path, "summary JSON"));
  cli::output_file(c->add_option("--csv", o->csv_path, "simulator log CSV"));
  c->add_flag("--check", o->check,
              "exit 1 unless the apex is within 5 % of the plan, the foot did not slip before the lift-off tick and no "
              "drive exceeded its limit");
  return [o, c]() { return c->parsed() ? run_replay(*o) : -1; };
}

}  // namespace springbok::sim_tool
