// leg_sim serve: the simulator as the leg's two drives on a socketcand bus, for the real
// firmware_app binary (docs/sim.md, "serve").
//   leg_sim serve --config config/awesome_leg.yaml --socketcand PORT
//                 [--firmware-config config/firmware.yaml] [--json F] [--initial-pose hip,knee]
//                 [--cut-drive-replies ID --cut-at flight|SECONDS] [--timeout S] [--duration S]
// Lock-step with the bus: every drive answers each frame at once with its state at the
// latest simulated tick, and simulated time advances one tick when both drives have
// received a frame since the last one. PORT 0 picks a free port; the port is printed
// ("listening on 127.0.0.1:PORT") before the server waits for its client. The run ends
// when the client disconnects; the summary goes to stdout and --json.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <iostream>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "springbok/cli/cli.hpp"
#include "springbok/firmware_app/firmware_config.hpp"
#include "springbok/model/leg_model.hpp"
#include "springbok/sim/drive_emulation.hpp"
#include "springbok/sim/leg_sim.hpp"
#include "springbok/sim/socketcand_server.hpp"
#include "springbok/trajectories/thrust_table.hpp"

namespace springbok::sim_tool {
namespace {

using springbok::cli::UsageError;
namespace fw = springbok::firmware_app;
using Clock = std::chrono::steady_clock;

std::string default_firmware_config() {
  const std::string sim_cfg = SPRINGBOK_DEFAULT_SIM_CONFIG;
  return sim_cfg.substr(0, sim_cfg.find_last_of('/') + 1) + "firmware.yaml";
}

struct ServeOptions {
  Common common;
  std::string port, firmware_config = default_firmware_config(), json_path, csv_path, initial_pose, cut_drive, cut_at;
  std::string timeout = "10", accept_timeout = "60", duration = "600";
};

/// Which drive's replies to cut, and from when: a simulated time, or the first lift-off.
struct Cut {
  int joint = -1;            ///< -1: no cut
  bool at_first_liftoff = false;
  double at_s = 0;
  std::optional<double> started_s;  ///< the first tick whose replies were cut
};

/// The drives' side of the lock-step: the simulator's controller is the bus.
class BusController final : public sim::Controller {
 public:
  BusController(sim::SocketcandServer& server, sim::DrivePair& drives, Cut cut, double timeout_s)
      : server_(server), drives_(drives), cut_(cut), timeout_(timeout_s) {}

  void observe_events(const std::vector<sim::Event>& events) override {
    if (!liftoff_s_)
      for (const sim::Event& e : events)
        if (e.kind == sim::EventKind::kLiftoff) {
          liftoff_s_ = e.time_s;
          break;
        }
  }

  sim::JointCommands step(const sim::SensorReadings& r) override {
    const Clock::time_point entered = Clock::now();
    if (ticks_ > 0) integration_us_.push_back(std::chrono::duration<double, std::micro>(entered - left_step_).count());
    last_ = r;
    ++ticks_;
    if (!finished_) serve_tick(r, true);
    const sim::JointCommands c = drives_.commands_at(r.time_s);
    track_damping(r.time_s, c);
    left_step_ = Clock::now();
    return c;
  }
  bool finished() const override { return finished_; }

  /// After the simulated run ended on its own: the leg stays where it came to rest, and
  /// the drives keep answering (at rest, no current) until the client leaves.
  void serve_frozen(const sim::LegState& final_state) {
    sim::SensorReadings r = last_;
    for (int j = 0; j < 2; ++j) {
      r.position_rad[static_cast<std::size_t>(j)] = final_state.q[j + 1];
      r.velocity_rad_per_s[static_cast<std::size_t>(j)] = 0;
      r.current_a[static_cast<std::size_t>(j)] = 0;
      r.fresh[static_cast<std::size_t>(j)] = true;
    }
    while (!finished_) serve_tick(r, false);
  }

  const std::string& end_reason() const { return end_reason_; }
  bool timed_out() const { return timed_out_; }
  const Cut& cut() const { return cut_; }
  nlohmann::json bus_json() const {
    return {{"frames_from_client", server_.frames_received()}, {"frames_to_client", server_.frames_sent()},
            {"errors_to_client", server_.errors_sent()},      {"frames_for_unknown_ids", unknown_id_frames_},
            {"replies_cut", replies_cut_},                   {"replies_missed_by_sensor_model", replies_missed_}};
  }
  /// Wall-clock time the simulator took per tick, between two steps [us]: it delays
  /// the next replies, so it must stay well below the bus period.
  nlohmann::json timing_json() {
    if (integration_us_.empty()) return nullptr;
    std::vector<double> v = integration_us_;
    std::sort(v.begin(), v.end());
    auto q = [&](double p) { return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))]; };
    return {{"ticks", v.size()}, {"p50_us", q(0.5)}, {"p99_us", q(0.99)}, {"max_us", v.back()}};
  }
  nlohmann::json damping_json() const {
    nlohmann::json j = {{"damped_ticks", damped_ticks_}};
    j["first_damped_time_s"] = first_damped_s_ ? nlohmann::json(*first_damped_s_) : nlohmann::json(nullptr);
    return j;
  }

 private:
  // Handles frames until both drives have been addressed this tick (advance = true), or
  // until the client leaves (advance = false: time stands still).
  void serve_tick(const sim::SensorReadings& r, bool advance) {
    std::array<bool, 2> addressed{false, false};
    Clock::time_point deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_));
    while (!(advance && addressed[0] && addressed[1])) {
      if (pending_.empty()) {
        const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
        if (left <= 0) {
          finish("wall_clock_timeout: no frame from the client for " + fmt(timeout_) + " s at simulated t = " +
                 fmt(r.time_s) + " s");
          timed_out_ = true;
          return;
        }
        std::vector<fw::CanFrame> got;
        if (!server_.poll(std::min(left, 0.5), got)) return finish("client_disconnected");
        pending_.insert(pending_.end(), got.begin(), got.end());
        continue;
      }
      const fw::CanFrame f = pending_.front();
      pending_.pop_front();
      deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_));
      const int j = drives_.joint_of(f.id);
      if (j < 0) {
        ++unknown_id_frames_;
        continue;
      }
      const std::optional<fw::CanFrame> reply = drives_.receive(f, r.time_s, r);
      if (!reply) continue;  // a frame the drive does not answer does not count as its command
      addressed[static_cast<std::size_t>(j)] = true;
      if (cut_active(j, r.time_s)) {
        ++replies_cut_;
        continue;
      }
      if (!r.fresh[static_cast<std::size_t>(j)]) {  // the sensor model's missed reply: the bus lost it
        ++replies_missed_;
        continue;
      }
      if (!server_.send_frame(*reply, std::llround(r.time_s * 1e6))) return finish("client_disconnected");
    }
  }

  bool cut_active(int joint, double t) {
    if (joint != cut_.joint) return false;
    const bool on = cut_.at_first_liftoff ? (liftoff_s_ && t >= *liftoff_s_) : t >= cut_.at_s;
    if (on && !cut_.started_s) cut_.started_s = t;
    return on;
  }

  // The damped safe state on the bus: every drive in motor mode, Kp 0, Kd > 0, no
  // feed-forward. "No feed-forward" is within one wire count of 0: a 12-bit torque field
  // over a symmetric range has no level at 0 (the nearest is half a count off).
  // Counted once the leg has been under control (a stiffness or a feed-forward on a
  // drive): the executive's Passive start, waiting for the drives' first replies, looks
  // the same on the wire but is no safe-state reaction.
  void track_damping(double t, const sim::JointCommands& c) {
    bool motor_mode = true, damped = true, controlling = false;
    for (int j = 0; j < 2; ++j) {
      const sim::DriveCommand& d = c[static_cast<std::size_t>(j)];
      const fw::ValueRange& tr = drives_.drive(j).spec().ranges.torque_nm;
      const double torque_count_nm = (tr.max - tr.min) / 4095.0;
      const bool no_feed_forward = std::abs(d.torque_ff_nm) <= torque_count_nm;
      motor_mode = motor_mode && drives_.drive(j).motor_mode();
      damped = damped && d.kp_nm_per_rad == 0 && d.kd_nm_s_per_rad > 0 && no_feed_forward;
      controlling = controlling || d.kp_nm_per_rad > 0 || !no_feed_forward;
    }
    if (!motor_mode) return;
    under_control_ = under_control_ || controlling;
    if (!damped || !under_control_) return;
    ++damped_ticks_;
    if (!first_damped_s_) first_damped_s_ = t;
  }

  void finish(const std::string& why) {
    finished_ = true;
    if (end_reason_.empty()) end_reason_ = why;
  }

  sim::SocketcandServer& server_;
  sim::DrivePair& drives_;
  Cut cut_;
  double timeout_;
  std::deque<fw::CanFrame> pending_;  ///< frames received but not yet handled (the next tick's)
  sim::SensorReadings last_{};
  Clock::time_point left_step_{};
  std::vector<double> integration_us_;
  std::optional<double> liftoff_s_, first_damped_s_;
  bool under_control_ = false;  ///< a command that was not the damped state has been on the bus
  bool finished_ = false, timed_out_ = false;
  std::string end_reason_;
  long ticks_ = 0, damped_ticks_ = 0, unknown_id_frames_ = 0, replies_cut_ = 0, replies_missed_ = 0;
};

/// The leg at rest with its tip on the ground in pose `q` (hip, knee).
sim::LegState standing(const model::Model& m, const std::array<double, 2>& q, double ground_m) {
  sim::LegState s;
  s.q = model::Vec3(0.0, q[0], q[1]);
  model::Kinematics k;
  model::forward_kinematics<double>(m, s.q, s.v, k);
  s.q[0] = ground_m - k.tip.y();
  return s;
}

// A flight shorter than this is a bounce or contact chatter, not a jump: 0.2 s of
// ballistic flight rises g t^2 / 8 = 5 cm (a jump of the leg flies ~0.5-0.7 s).
constexpr double kMinJumpFlightS = 0.2;

nlohmann::json flights_json(const sim::RunResult& r) {
  // A flight: a lift-off and the touchdown that ends it; its apex from the log.
  nlohmann::json flights = nlohmann::json::array();
  bool in_flight = false;
  double up_s = 0;
  for (const sim::Event& e : r.events) {
    if (e.kind == sim::EventKind::kLiftoff) {
      in_flight = true;
      up_s = e.time_s;
    }
    if (e.kind == sim::EventKind::kTouchdown && in_flight) {
      double apex = -1e9;
      for (const sim::LogRow& w : r.log)
        if (w.time_s >= up_s && w.time_s <= e.time_s) apex = std::max(apex, w.q[0]);
      flights.push_back({{"liftoff_s", up_s}, {"touchdown_s", e.time_s}, {"flight_s", e.time_s - up_s},
                         {"apex_base_height_m", apex}, {"impact_energy_lost_j", e.energy_lost_j}});
      in_flight = false;
    }
  }
  return flights;
}

int run_serve(const ServeOptions& o) {
  if (!o.json_path.empty()) springbok::cli::require_writable_output("--json", o.json_path);
  if (!o.csv_path.empty()) springbok::cli::require_writable_output("--csv", o.csv_path);
  const double port_flag = number_flag("--socketcand", o.port, 0, 65535, false, "(TCP port; 0: a free one)");
  if (port_flag != std::floor(port_flag)) throw UsageError("--socketcand: expected a whole port number, got " + o.port);
  const int port = static_cast<int>(port_flag);
  const double timeout = number_flag("--timeout", o.timeout, 0, 3600, true, "s of wall-clock time without a frame");
  const double accept_timeout = number_flag("--accept-timeout", o.accept_timeout, 0, 3600, true, "s");
  const double duration = number_flag("--duration", o.duration, 0, 86400, true, "s of simulated time at most");
  const Loaded l = load(o.common);
  springbok::cli::require_input_file("--firmware-config", o.firmware_config);
  const fw::FirmwareConfig fc = fw::load_firmware_config(o.firmware_config);
  fw::check_against_leg(fc, l.leg);

  std::array<sim::EmulatedDriveSpec, 2> specs;
  for (int j = 0; j < 2; ++j) {
    const fw::DriveConfig& d = fc.drives[static_cast<std::size_t>(j)];
    if (d.id > 0x7FF || d.id == fc.host_id)
      throw UsageError(o.firmware_config + ": drives." + d.joint + ".id " + std::to_string(d.id) +
                       ": expected a standard CAN id other than the host id " + std::to_string(fc.host_id));
    specs[static_cast<std::size_t>(j)] = sim::EmulatedDriveSpec{static_cast<std::uint8_t>(d.id), d.ranges, fc.host_id,
                                                                 0.025, fc.drives_report_bus_voltage};
  }

  Cut cut;
  if (o.cut_drive.empty() != o.cut_at.empty()) throw UsageError("--cut-drive-replies and --cut-at go together");
  if (!o.cut_drive.empty()) {
    const double id = number_flag("--cut-drive-replies", o.cut_drive, 0, 0x7FF, false, "(a drive's CAN id)");
    for (int j = 0; j < 2; ++j)
      if (specs[static_cast<std::size_t>(j)].can_id == id) cut.joint = j;
    if (cut.joint < 0)
      throw UsageError("--cut-drive-replies: expected the id of a drive in " + o.firmware_config + " (" +
                       std::to_string(specs[0].can_id) + " or " + std::to_string(specs[1].can_id) + "), got " + o.cut_drive);
    if (o.cut_at == "flight") cut.at_first_liftoff = true;
    else cut.at_s = number_flag("--cut-at", o.cut_at, 0, 86400, false, "s of simulated time (or 'flight': the first lift-off)");
  }

  sim::LegSimulator simulator(l.leg, l.sim);
  const model::Model& m = simulator.model();
  std::array<double, 2> pose{};
  std::string pose_source;
  if (!o.initial_pose.empty()) {
    const auto& jh = l.leg.joints[0];
    const auto& jk = l.leg.joints[1];
    pose = pair_flag("--initial-pose", o.initial_pose, {jh.position_min_rad, jk.position_min_rad},
                     {jh.position_max_rad, jk.position_max_rad}, "rad (the joint limits)");
    pose_source = "--initial-pose";
  } else if (const trajectories::ThrustTable* t = trajectories::find_thrust_table(fc.thrust_table)) {
    pose = {t->samples[0].q_rad[0], t->samples[0].q_rad[1]};  // where Settle takes the leg anyway
    pose_source = "thrust table " + fc.thrust_table + " (start pose)";
  } else {
    const trajectories::LandingGains g = landing_gains("baseline", l.leg, 0, "baseline");
    pose = {g.q_landing_rad[0], g.q_landing_rad[1]};
    pose_source = "baseline landing configuration (thrust table " + fc.thrust_table + " is not compiled)";
  }
  const sim::LegState initial = standing(m, pose, l.sim.ground_height_m);

  std::unique_ptr<springbok::cli::OutputFile> json_out, csv_out;
  if (!o.json_path.empty()) json_out = std::make_unique<springbok::cli::OutputFile>("--json", o.json_path);
  if (!o.csv_path.empty()) csv_out = std::make_unique<springbok::cli::OutputFile>("--csv", o.csv_path);
  sim::SocketcandServer server(fc.bus.interface, static_cast<std::uint16_t>(port));
  std::printf("leg_sim serve: listening on 127.0.0.1:%u (socketcand, bus %s; drives %u hip, %u knee; standing at "
              "[%.4f, %.4f] rad from the %s)\n",
              server.port(), fc.bus.interface.c_str(), specs[0].can_id, specs[1].can_id, pose[0], pose[1],
              pose_source.c_str());
  std::fflush(stdout);
  if (!server.accept_client(accept_timeout))
    throw std::runtime_error("no client connected to 127.0.0.1:" + std::to_string(server.port()) + " within " +
                             fmt(accept_timeout) + " s (--accept-timeout)");

  sim::DrivePair drives(m, specs);
  BusController bus(server, drives, cut, timeout);
  sim::RunOptions ro;
  ro.stop_when_settled = false;  // the leg stands still between jumps: that is no end
  const sim::RunResult r = simulator.run(initial, bus, duration, ro);
  if (r.termination == sim::Termination::kIntegratorFailure) std::fprintf(stderr, "leg_sim serve: integration failed: %s\n", r.message.c_str());
  if (r.termination != sim::Termination::kControllerFinished) bus.serve_frozen(r.final_state);

  nlohmann::json j;
  j["end_reason"] = bus.end_reason();
  j["termination"] = sim::to_string(r.termination);
  j["fell"] = r.termination == sim::Termination::kKneeGround || r.termination == sim::Termination::kHipGround ||
              r.termination == sim::Termination::kGuideEnd;
  j["simulated_time_s"] = r.end_time_s;
  const nlohmann::json flights = flights_json(r);
  nlohmann::json jumps = nlohmann::json::array();
  for (const auto& f : flights)
    if (f["flight_s"].get<double>() >= kMinJumpFlightS) jumps.push_back(f);
  j["jumps"] = jumps.size();
  j["jump_flights"] = jumps;
  j["bounces"] = flights.size() - jumps.size();  // shorter flights (contact chatter included)
  int touchdowns = 0, liftoffs = 0;
  for (const sim::Event& e : r.events) {
    touchdowns += e.kind == sim::EventKind::kTouchdown;
    liftoffs += e.kind == sim::EventKind::kLiftoff;
  }
  j["touchdowns"] = touchdowns;
  j["liftoffs"] = liftoffs;
  j["end_stop_hits"] = r.end_stop_hits;
  j["regen_energy_j"] = r.energy.regen_j;
  j["net_battery_energy_j"] = r.energy.battery_net_j;
  double v_max = 0;
  for (const sim::LogRow& w : r.log) v_max = std::max(v_max, w.bus_voltage_v);
  j["max_bus_voltage_v"] = v_max;
  nlohmann::json faults = bus.damping_json();
  nlohmann::json dj = nlohmann::json::array();
  long watchdog_trips = 0, exits = 0;
  for (int k = 0; k < 2; ++k) {
    const sim::DriveCounters& c = drives.drive(k).counters();
    watchdog_trips += c.watchdog_trips;
    exits += c.exit_motor_mode;
    dj.push_back({{"joint", k == 0 ? "hip" : "knee"}, {"id", specs[static_cast<std::size_t>(k)].can_id},
                  {"commands", c.commands}, {"ignored_not_in_motor_mode", c.ignored_not_in_motor_mode},
                  {"enter_motor_mode", c.enter_motor_mode}, {"exit_motor_mode", c.exit_motor_mode},
                  {"set_zero", c.set_zero}, {"malformed", c.malformed}, {"replies", c.replies},
                  {"watchdog_trips", c.watchdog_trips}, {"motor_mode_at_end", drives.drive(k).motor_mode()}});
  }
  faults["watchdog_trips"] = watchdog_trips;
  faults["exit_motor_mode_frames"] = exits;
  j["faults_seen"] = faults;
  j["drives"] = dj;
  j["bus"] = bus.bus_json();
  j["simulator_wall_time_per_tick"] = bus.timing_json();
  if (cut.joint >= 0) {
    j["cut"] = {{"drive_id", specs[static_cast<std::size_t>(cut.joint)].can_id}, {"at", o.cut_at}};
    j["cut"]["started_s"] = bus.cut().started_s ? nlohmann::json(*bus.cut().started_s) : nlohmann::json(nullptr);
  }
  j["initial_pose_rad"] = pose;
  j["initial_pose_source"] = pose_source;
  j["config"] = o.common.config;
  j["firmware_config"] = o.firmware_config;
  std::cout << j.dump(2) << "\n";
  if (json_out) json_out->stream() << j.dump(2) << "\n";
  if (csv_out) sim::write_csv(csv_out->stream(), r);
  springbok::cli::commit_all({json_out.get(), csv_out.get()});
  if (bus.timed_out()) {
    std::fprintf(stderr, "leg_sim serve: %s\n", bus.end_reason().c_str());
    return 1;
  }
  return 0;
}

}  // namespace

Command add_serve_command(CLI::App& app) {
  auto o = std::make_shared<ServeOptions>();
  CLI::App* serve = app.add_subcommand("serve", "the simulator as the leg's drives on a socketcand bus (lock-step), "
                                                "for the real firmware_app");
  add_common(serve, o->common);
  serve->add_option("--socketcand", o->port, "TCP port on 127.0.0.1 (0: a free one, printed)")->required();
  cli::input_file(serve->add_option("--firmware-config", o->firmware_config, "the drives' ids and ranges, the bus name"))
      ->capture_default_str();
  cli::output_file(serve->add_option("--json", o->json_path, "summary JSON (jumps, touchdowns, faults seen, regen)"));
  cli::output_file(serve->add_option("--csv", o->csv_path, "the simulator's log (docs/sim.md, Outputs)"));
  serve->add_option("--initial-pose", o->initial_pose,
                    "standing pose 'hip,knee' [rad] (default: the thrust table's start pose)");
  serve->add_option("--cut-drive-replies", o->cut_drive, "CAN id of a drive whose replies stop (fault injection)");
  serve->add_option("--cut-at", o->cut_at, "when: 'flight' (the first lift-off) or a simulated time [s]");
  serve->add_option("--timeout", o->timeout, "wall-clock seconds without a frame that end the run")->capture_default_str();
  serve->add_option("--accept-timeout", o->accept_timeout, "wall-clock seconds to wait for the client")->capture_default_str();
  serve->add_option("--duration", o->duration, "simulated seconds at most")->capture_default_str();
  return [o, serve]() -> int {
    if (!serve->parsed()) return -1;
    return run_serve(*o);
  };
}

}  // namespace springbok::sim_tool
