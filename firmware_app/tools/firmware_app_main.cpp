// firmware_app: the leg computer's program (docs/firmware.md). Loads and checks the
// configs and tables, opens the bus, starts the drives, runs the executive at 1 kHz
// under the tier-2 supervisor, logs, and exits motor mode on the way out. Also
// `firmware_app replay LOG.csv` and `firmware_app replay --candump LOG.log`.
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>
#include <optional>

#include "springbok/cli/cli.hpp"
#include "springbok/firmware_app/controller.hpp"
#include "springbok/firmware_app/firmware_config.hpp"
#include "springbok/firmware_app/loopback_transport.hpp"
#include "springbok/firmware_app/realtime.hpp"
#include "springbok/firmware_app/replay.hpp"
#include "springbok/firmware_app/run_log.hpp"
#include "springbok/firmware_app/socketcan_transport.hpp"
#include "springbok/firmware_app/socketcand.hpp"
#include "springbok/firmware_app/startup.hpp"
#include "springbok/fsm/executive.hpp"
#include "springbok/fsm/executive_config.hpp"
#include "springbok/model/config_hash.hpp"
#include "springbok/model/leg_config.hpp"
#include "springbok/model/leg_model.hpp"
#include "springbok/trajectories/landing_table.hpp"
#include "springbok/trajectories/stance_placement.hpp"
#include "springbok/trajectories/thrust_table.hpp"

namespace fw = springbok::firmware_app;
namespace cli = springbok::cli;
namespace model = springbok::model;
namespace fsm = springbok::fsm;
namespace traj = springbok::trajectories;

namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_signal(int) { g_stop = 1; }

class ExecutiveStepper final : public fw::TickStepper {
 public:
  template <class... A>
  explicit ExecutiveStepper(A&&... a) : exec_(std::forward<A>(a)...) {}
  const fsm::Outputs& step(const fsm::Inputs& in) override { return exec_.step(in); }

 private:
  fsm::Executive exec_;
};

// Everything the executive runs on, loaded and cross-checked.
struct Loaded {
  model::LegConfig leg;
  std::uint64_t leg_hash = 0;
  std::unique_ptr<model::Model> model;
  fsm::ExecutiveConfig exec;
  const traj::ThrustTable* thrust = nullptr;
  const traj::LandingTable* landing = nullptr;
  fsm::LandingMode landing_mode = fsm::LandingMode::kOptimized;
};

Loaded load_all(const std::string& leg_path, const std::string& exec_path, const std::string& thrust_name,
                const std::string& landing_mode, const std::string& where) {
  Loaded l;
  cli::require_input_file(where + " leg_config", leg_path);
  l.leg = model::load_leg_config(leg_path);
  l.leg_hash = model::leg_config_hash(l.leg);
  l.model = std::make_unique<model::Model>(model::Model::from_config(l.leg));
  cli::require_input_file(where + " executive_config", exec_path);
  l.exec = fsm::load_executive_config(exec_path);
  l.thrust = traj::find_thrust_table(thrust_name);
  if (!l.thrust) {
    std::string names;
    for (const traj::ThrustTable* t : traj::thrust_tables()) names += (names.empty() ? "" : ", ") + std::string(t->name);
    throw cli::UsageError(where + " thrust_table: no compiled thrust table named '" + thrust_name + "' (compiled: " +
                          (names.empty() ? "none; build one with `offline_opt takeoff --table NAME`" : names) + ")");
  }
  if (const std::string why = traj::check_table_leg(*l.thrust, l.leg_hash); !why.empty()) throw cli::UsageError(where + " thrust_table: " + why);
  l.landing = &traj::landing_table();
  l.landing_mode = landing_mode == "baseline" ? fsm::LandingMode::kBaseline : fsm::LandingMode::kOptimized;
  if (l.landing_mode == fsm::LandingMode::kOptimized && l.landing->provenance.leg_config_hash != l.leg_hash) {
    traj::LandingGains g;
    const auto s = traj::lookup_landing(*l.landing, l.leg_hash, 1.0, g);
    throw cli::UsageError(where + " landing_mode optimized: " + traj::landing_lookup_message(*l.landing, l.leg_hash, 1.0, s));
  }
  // The foot placement (the executive would latch Fault(stance_placement_refused) at Start).
  if (l.landing_mode == fsm::LandingMode::kOptimized) {
    if (const std::string why = traj::check_stance_placement(*l.thrust, *l.landing, *l.model); !why.empty())
      throw cli::UsageError(where + " thrust_table '" + thrust_name + "' with landing_mode optimized: " + why);
  }
  return l;
}

struct TransportSpec {
  fw::TransportKind kind;
  std::string interface, host;
  int port = 0;
};

// socketcan:IFACE | socketcand:HOST:PORT:BUS | loopback
TransportSpec parse_transport(const std::string& s, const fw::FirmwareConfig& c) {
  TransportSpec t{c.bus.transport, c.bus.interface, c.bus.socketcand_host, c.bus.socketcand_port};
  if (s.empty()) return t;
  auto bad = [&]() {
    return cli::UsageError("--transport: expected socketcan:IFACE, socketcand:HOST:PORT:BUS or loopback, got '" + s + "'");
  };
  if (s == "loopback") {
    t.kind = fw::TransportKind::kLoopback;
    return t;
  }
  if (s.rfind("socketcan:", 0) == 0) {
    t.kind = fw::TransportKind::kSocketCan;
    t.interface = s.substr(10);
    if (t.interface.empty() || t.interface.size() > 15 || t.interface.find(':') != std::string::npos) throw bad();
    return t;
  }
  if (s.rfind("socketcand:", 0) == 0) {
    t.kind = fw::TransportKind::kSocketcand;
    const std::string rest = s.substr(11);
    const auto last = rest.rfind(':');
    if (last == std::string::npos) throw bad();
    const auto mid = rest.rfind(':', last - 1);
    if (mid == std::string::npos || last == 0) throw bad();
    t.host = rest.substr(0, mid);
    const std::string port = rest.substr(mid + 1, last - mid - 1);
    t.interface = rest.substr(last + 1);
    if (t.host.empty() || port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos ||
        t.interface.empty() || t.interface.size() > 15)
      throw bad();
    t.port = std::stoi(port);
    if (t.port < 1 || t.port > 65535) throw bad();
    return t;
  }
  throw bad();
}

std::string describe(const TransportSpec& t) {
  switch (t.kind) {
    case fw::TransportKind::kSocketCan: return "socketcan " + t.interface;
    case fw::TransportKind::kSocketcand: return "socketcand " + t.host + ":" + std::to_string(t.port) + " bus " + t.interface;
    case fw::TransportKind::kLoopback: return "loopback (in-process; no drives answer: dry runs and tests only)";
  }
  return "?";
}

void make_dirs(const std::string& dir) {
  std::string path;
  for (std::size_t i = 0; i <= dir.size(); ++i) {
    if (i == dir.size() || dir[i] == '/') {
      if (!path.empty()) mkdir(path.c_str(), 0775);
    }
    if (i < dir.size()) path += dir[i];
  }
  struct stat st{};
  if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) throw cli::UsageError("--log-dir: cannot create directory " + dir);
  if (access(dir.c_str(), W_OK) != 0) throw cli::UsageError("--log-dir: cannot write in " + dir);
}

// The log directory exists and is writable, or can be made: its nearest existing
// ancestor is a writable directory.
void check_log_dir_creatable(const std::string& dir) {
  std::string d = dir;
  struct stat st{};
  while (stat(d.c_str(), &st) != 0) {
    const auto slash = d.find_last_of('/');
    if (slash == std::string::npos) {
      d = ".";
      break;
    }
    d = slash == 0 ? "/" : d.substr(0, slash);
  }
  if (stat(d.c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || access(d.c_str(), W_OK) != 0)
    throw cli::UsageError("--log-dir: cannot create or write " + dir + " (" + d + " is not a writable directory)");
}

std::string absolute(const std::string& p) {
  if (!p.empty() && p[0] == '/') return p;
  char buf[4096];
  if (!getcwd(buf, sizeof buf)) return p;
  return std::string(buf) + "/" + p;
}

std::string run_name() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
  return std::string(buf) + "_" + std::to_string(getpid());
}

// Opens the bus of `spec`; throws fw::TransportError naming the interface or server.
std::unique_ptr<fw::Transport> open_bus(const TransportSpec& spec, const fw::FirmwareConfig& config) {
  if (spec.kind == fw::TransportKind::kSocketCan) {
    if (config.bus.configure_interface) {
      const fw::CanInterface iface{spec.interface};
      try {
        iface.stop();
      } catch (const fw::TransportError&) {
      }
      iface.set_bitrate(config.bus.bitrate_bps);
      iface.start();
    }
    if (config.bus.restart_after_bus_off) {
      const fw::CanInterface iface{spec.interface};
      if (iface.state() == fw::CanState::kBusOff) iface.restart();
    }
    fw::SocketCanOptions o;
    o.interface = spec.interface;
    o.receive_ids = {config.host_id};
    return fw::SocketCanTransport::open(o);
  }
  if (spec.kind == fw::TransportKind::kSocketcand) {
    fw::SocketcandOptions o;
    o.host = spec.host;
    o.port = spec.port;
    o.bus = spec.interface;
    o.connect_timeout_s = config.bus.connect_timeout_s;
    o.reply_timeout_s = config.bus.reply_timeout_s;
    return fw::SocketcandTransport::connect(o);
  }
  return std::make_unique<fw::LoopbackTransport>(1024, spec.interface);
}

int run(const std::string& config_path, const std::string& transport_flag, bool dry_run, int jumps, std::string log_dir, bool lockstep) {
  cli::require_input_file("--config", config_path);
  const fw::FirmwareConfig config = fw::load_firmware_config(config_path);
  const TransportSpec spec = parse_transport(transport_flag, config);
  Loaded l = load_all(config.leg_config_path, config.executive_config_path, config.thrust_table, config.landing_mode, config_path + ":");
  fw::check_against_leg(config, l.leg);
  fw::check_gains_fit_drives(config, l.exec.safety.max_kp_nm_per_rad, l.exec.safety.max_kd_nm_s_per_rad,
                             config.executive_config_path);
  fw::check_against_executive(config, l.exec.tick_s, l.exec.safety.bus_voltage_range_v[0], l.exec.safety.bus_voltage_range_v[1],
                              config.executive_config_path, l.leg);
  if (lockstep && spec.kind == fw::TransportKind::kSocketCan)
    throw cli::UsageError("--lockstep: only for a simulated bus (socketcand or loopback); a real CAN bus runs on the clock");
  if (log_dir.empty()) log_dir = config.log_dir;

  std::printf("firmware_app: config %s\n", config_path.c_str());
  std::printf("  leg          %s (hash %016llx)\n", l.leg.source.c_str(), static_cast<unsigned long long>(l.leg_hash));
  std::printf("  executive    %s\n", config.executive_config_path.c_str());
  std::printf("  thrust table %s (%d samples, planned apex tip height %.3f m), leg hash checked\n", l.thrust->name,
              l.thrust->num_samples, l.thrust->planned_apex_tip_height_m);
  std::printf("  landing      %s (table of %d entries, %s)\n", config.landing_mode.c_str(), l.landing->num_entries,
              l.landing->provenance.leg_config_hash == l.leg_hash ? "leg hash checked" : "built for another leg: baseline only");
  std::printf("  bus          %s, %u bit/s%s\n", describe(spec).c_str(), config.bus.bitrate_bps,
              config.bus.configure_interface && spec.kind == fw::TransportKind::kSocketCan ? " (set via libsocketcan)" : "");
  for (const auto& d : config.drives)
    std::printf("  drive        %-4s id %u, replies on id %u, torque range [%g, %g] Nm\n", d.joint.c_str(), static_cast<unsigned>(d.id),
                static_cast<unsigned>(config.host_id), d.ranges.torque_nm.min, d.ranges.torque_nm.max);
  if (lockstep)
    std::printf("  loop         lock-step with the simulated bus: each tick waits up to %g s for the replies, no deadlines\n",
                config.bus.reply_timeout_s);
  else
    std::printf("  loop         %g Hz, CPU %d, SCHED_FIFO %d when permitted\n", config.loop.rate_hz, config.loop.cpu, config.loop.priority);
  std::printf("  supervisor   silent %g s, over-voltage %g V, %d missed deadlines, damping Kd %g Nm s/rad\n",
              config.supervisor.drive_silent_s, config.supervisor.over_voltage_v, config.supervisor.deadline_miss_streak,
              config.supervisor.damping_kd_nm_s_per_rad);
  std::printf("  plan         %s\n", jumps > 0 ? ("start, " + std::to_string(jumps) + " jump(s), stop, exit motor mode").c_str()
                                               : "start and stand until SIGINT/SIGTERM");
  std::printf("  logs         %s/firmware_<run>.csv and .log\n", log_dir.c_str());
  if (dry_run) {
    check_log_dir_creatable(log_dir);
    std::printf("dry run: configs, tables and transport settings valid; nothing opened\n");
    return 0;
  }

  // The bus (first: a bus that does not open leaves no empty log directory behind).
  std::unique_ptr<fw::Transport> bus;
  try {
    bus = open_bus(spec, config);
  } catch (const fw::TransportError& e) {
    std::fprintf(stderr, "firmware_app: error: %s\n", e.what());
    return fw::exit_code::kBusFailed;
  }
  make_dirs(log_dir);

  const std::string name = run_name();
  const std::vector<std::string> meta = {
      "springbok firmware_app run log",
      "firmware_config: " + absolute(config_path),
      "leg_config: " + absolute(config.leg_config_path),
      "executive_config: " + absolute(config.executive_config_path),
      "thrust_table: " + config.thrust_table,
      "landing_mode: " + config.landing_mode,
      "leg_config_hash: " + std::to_string(l.leg_hash),
      "transport: " + bus->describe(),
  };
  std::optional<fw::LogWriter> log_storage;
  try {
    log_storage.emplace(fw::run_log_paths(log_dir, name), bus->interface_name(), meta);
  } catch (const std::runtime_error& e) {  // before start-up: nothing was enabled
    std::fprintf(stderr, "firmware_app: error: %s\n", e.what());
    return fw::exit_code::kLogWriteFailed;
  }
  fw::LogWriter& log = *log_storage;
  const std::int64_t origin_ns = fw::monotonic_ns();
  const std::int64_t epoch_us = fw::realtime_us();
  auto now_us = [&] { return (fw::monotonic_ns() - origin_ns) / 1000; };

  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  try {
    const fw::StartupReport sr = fw::start_drives(
        *bus, config, l.leg, [&](const fw::FrameRecord& r) { log.push_frame(fw::FrameRecord{epoch_us + r.timestamp_us, r.frame, r.is_error, r.error_classes}); },
        now_us);
    std::printf("start-up: hip at %.4f rad, knee at %.4f rad; motor mode entered\n", sr.probe[0].position_rad, sr.probe[1].position_rad);
  } catch (const fw::StartupError& e) {
    std::fprintf(stderr, "firmware_app: error: %s\n", e.what());
    const fw::RunEnd end = fw::close_run_logs(log, fw::exit_code::kStartupFailed);
    if (!end.log_error.empty()) std::fprintf(stderr, "firmware_app: error: %s\n", end.log_error.c_str());
    return end.exit_code;
  }

  ExecutiveStepper exec(*l.model, l.exec, *l.thrust, *l.landing, l.landing_mode);
  fw::Controller ctrl(config, *l.model, *bus, exec, jumps, &log, epoch_us);
  std::fflush(stdout);
  if (lockstep) {
    ctrl.set_lockstep_reply_wait(static_cast<std::int64_t>(config.bus.reply_timeout_s * 1e6));
    fw::run_lockstep(ctrl, g_stop, origin_ns);
  } else {
    const fw::RealtimeSetup rt = fw::prepare_realtime(config.loop);
    for (const std::string& w : rt.warnings) std::fprintf(stderr, "firmware_app: warning: %s\n", w.c_str());
    std::printf("real-time: memory %s, SCHED_FIFO %s, CPU affinity %s\n", rt.memory_locked ? "locked" : "NOT locked",
                rt.fifo ? ("granted (priority " + std::to_string(config.loop.priority) + ")").c_str() : "refused",
                rt.pinned ? ("CPU " + std::to_string(config.loop.cpu)).c_str() : "none");
    std::fflush(stdout);
    fw::run_realtime(ctrl, config.loop.rate_hz, g_stop, origin_ns);
  }
  // The report comes first whatever the logs: it is then the only record of the run.
  const fw::RunEnd end = fw::close_run_logs(log, ctrl.exit_code());

  const fw::ControllerStats& s = ctrl.stats();
  char trips[160];
  std::printf("run %s: %llu ticks, %u jump(s) completed, phase %d, executive fault %d\n", name.c_str(),
              static_cast<unsigned long long>(s.ticks), ctrl.last_outputs().jumps_completed, static_cast<int>(ctrl.last_outputs().phase),
              static_cast<int>(ctrl.last_outputs().fault));
  std::printf("  supervisor   %s", fw::describe_trips(ctrl.supervisor().trips(), trips));
  if (ctrl.supervisor().latched())
    std::printf(" (latched at tick %llu, joint %d)", static_cast<unsigned long long>(ctrl.supervisor().latch_tick()), ctrl.supervisor().tripped_joint());
  std::printf("; damping frames sent %llu\n", static_cast<unsigned long long>(s.damping_frames));
  std::printf("  timing       overruns %llu, late replies %llu, lateness p50 %.0f us, p99 %.0f us, p99.9 %.0f us, max %.0f us\n",
              static_cast<unsigned long long>(s.overruns), static_cast<unsigned long long>(s.late_replies), s.lateness.quantile_us(0.5),
              s.lateness.quantile_us(0.99), s.lateness.quantile_us(0.999), static_cast<double>(s.lateness.max_ns()) * 1e-3);
  const fw::TransportCounters& c = bus->counters();
  std::printf("  bus          sent %llu, received %llu, error events %llu, ENOBUFS %llu, EAGAIN %llu, failed %llu, malformed %llu, unknown %llu\n",
              static_cast<unsigned long long>(c.frames_sent), static_cast<unsigned long long>(c.frames_received),
              static_cast<unsigned long long>(c.error_events), static_cast<unsigned long long>(c.tx_enobufs),
              static_cast<unsigned long long>(c.tx_eagain), static_cast<unsigned long long>(c.tx_failed),
              static_cast<unsigned long long>(c.rx_malformed), static_cast<unsigned long long>(s.unknown_frames));
  std::printf("  logs         %s, %s (dropped records %llu)%s\n", log.paths().csv.c_str(), log.paths().candump.c_str(),
              static_cast<unsigned long long>(log.dropped()), end.log_error.empty() ? "" : ": NOT WRITTEN (below)");
  if (!end.log_error.empty()) {
    std::fflush(stdout);
    std::fprintf(stderr, "firmware_app: error: %s\n", end.log_error.c_str());
  }
  std::printf("exit %d\n", end.exit_code);
  return end.exit_code;
}

int replay(const std::string& path, bool candump, const std::string& config_path) {
  cli::require_input_file("replay", path);
  if (candump) {
    fw::FirmwareConfig config;
    if (!config_path.empty()) {
      cli::require_input_file("--config", config_path);
      config = fw::load_firmware_config(config_path);
    } else {
      config.drives[0] = {"hip", 1, {}};
      config.drives[1] = {"knee", 2, {}};
      std::fprintf(stderr, "firmware_app: note: no --config: drive ids 1 (hip), 2 (knee) and the codec's default ranges\n");
    }
    fw::CandumpSummary s;
    try {
      s = fw::decode_candump_log(path, config, std::cout);
    } catch (const std::runtime_error& e) {  // a malformed or cut line, named by file and line
      std::cout.flush();
      throw cli::UsageError(e.what());
    }
    std::printf("%llu frames: %llu commands, %llu replies, %llu mode frames, %llu bus errors, %llu other\n",
                static_cast<unsigned long long>(s.lines), static_cast<unsigned long long>(s.commands),
                static_cast<unsigned long long>(s.replies), static_cast<unsigned long long>(s.special),
                static_cast<unsigned long long>(s.errors), static_cast<unsigned long long>(s.other));
    return 0;
  }
  fw::CsvLog log;
  try {
    log = fw::read_csv_log(path);
  } catch (const std::runtime_error& e) {
    throw cli::UsageError(e.what());
  }
  // 0 ticks verify nothing (a start-up failure's log: header and end record only).
  if (log.rows.empty())
    throw cli::UsageError(path + ": nothing to replay: the log has no tick rows (the run ended before its first tick, "
                                 "e.g. its start-up failed)");
  for (const char* k : {"leg_config", "executive_config", "thrust_table", "landing_mode", "leg_config_hash"})
    if (!log.meta.count(k)) throw cli::UsageError(path + ": the log's header has no '# " + std::string(k) + ": ...' line");
  Loaded l = load_all(log.meta["leg_config"], log.meta["executive_config"], log.meta["thrust_table"], log.meta["landing_mode"], path + ":");
  if (std::to_string(l.leg_hash) != log.meta["leg_config_hash"])
    throw cli::UsageError(path + ": the leg config " + log.meta["leg_config"] + " changed since the run (hash " + std::to_string(l.leg_hash) +
                          ", logged " + log.meta["leg_config_hash"] + "): the replay would not be the run's");
  ExecutiveStepper exec(*l.model, l.exec, *l.thrust, *l.landing, l.landing_mode);
  const fw::ReplayResult r = fw::replay_ticks(log.rows, exec);
  if (!r.identical) {
    std::printf("replay %s: DIFFERS at tick %llu (after %llu identical ticks): %s\n", path.c_str(),
                static_cast<unsigned long long>(r.first_differing_tick), static_cast<unsigned long long>(r.ticks - 1), r.difference.c_str());
    return 1;
  }
  // Ticks the writer dropped after the last row (a gap is refused when read): what the
  // executive did then is not in the log, so the run is not verified.
  if (log.dropped_tick_records > 0) {
    std::printf("replay %s: incomplete: the writer dropped %llu tick records (its log ring was full), so the run is not "
                "verified; the %llu logged ticks replay identical\n",
                path.c_str(), static_cast<unsigned long long>(log.dropped_tick_records), static_cast<unsigned long long>(r.ticks));
    return 2;
  }
  // The replay re-runs the executive only: the tier-2 supervisor and the mode depend on
  // what the CSV does not hold (bus errors, malformed replies), the timings on the clock.
  std::printf("replay %s: %llu ticks, outputs bit-identical (the executive's; supervisor_trips, mode, late_ns, compute_ns "
              "are the controller's and not replayed)\n",
              path.c_str(), static_cast<unsigned long long>(r.ticks));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"firmware_app: the leg computer's program: drives over CAN, the executive at 1 kHz, tier-2 safety, logs "
               "(docs/firmware.md). Exit codes: 0 done or stopped by SIGINT/SIGTERM, 1 internal error, 2 bad flags or config, "
               "3 supervisor fault, 4 executive fault, 5 start-up failed, 6 the run's log files could not be created or "
               "written (a run that faulted keeps 3/4/5; a log directory that cannot be made is 2), 7 the bus could not be opened (interface or socketcand server named). "
               "replay: 0 outputs bit-identical, 1 they differ, 2 the log is not complete (cut, a gap, ticks the writer "
               "dropped) or not readable.",
               "firmware_app"};
  std::string config, transport, log_dir;
  bool dry_run = false, lockstep = false;
  int jumps = 0;
  app.add_option("--config", config, "Firmware config (config/firmware.yaml)");
  app.add_option("--transport", transport, "socketcan:IFACE | socketcand:HOST:PORT:BUS | loopback (default: the config's bus)");
  app.add_flag("--dry-run", dry_run, "Validate configs, tables and transport settings, print the plan, exit");
  app.add_option("--jumps", jumps, "Jump N times, stop and exit 0 (default 0: stand until SIGINT/SIGTERM)")->check(CLI::Range(0, 1000000));
  app.add_option("--log-dir", log_dir, "Directory of the run's logs (default: the config's log.dir)");
  app.add_flag("--lockstep", lockstep,
               "Pace ticks by the replies of a simulated bus (leg_sim serve) instead of the clock: each tick waits for "
               "the drives' answers (up to bus.socketcand.reply_timeout_s), no deadlines. Never on a real bus.");
  CLI::App* rep = app.add_subcommand("replay", "Re-run the executive on a run's CSV log and verify its outputs bit for bit, or decode a candump log");
  std::string replay_path, replay_config;
  bool candump = false;
  rep->add_option("LOG", replay_path, "firmware_<run>.csv (or .log with --candump)")->required();
  rep->add_flag("--candump", candump, "Decode a candump-format frame log instead");
  rep->add_option("--config", replay_config, "Firmware config for the drive ids and ranges (--candump)");
  return cli::run(app, argc, argv, [&]() {
    if (rep->parsed()) return replay(replay_path, candump, replay_config);
    if (config.empty()) throw cli::UsageError("--config is required (e.g. --config config/firmware.yaml)");
    return run(config, transport, dry_run, jumps, log_dir, lockstep);
  });
}
