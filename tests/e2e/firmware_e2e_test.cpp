// End to end: the real firmware_app binary jumps the simulated leg over socketcand on
// the loopback interface (this machine has no AF_CAN, protocols.md), against
// `leg_sim serve`, whose two simulated drives speak the MIT protocol frame by frame in
// lock-step with the bus (docs/sim.md, "serve"). The firmware runs with --lockstep
// (each tick paced by the drives' replies, docs/firmware.md): both ends then advance
// one millisecond per bus round trip, so a run is the same tick for tick however busy
// the two cores are; the wall-clock loop has its own tests in tests/firmware_app.
//  1. three jumps: all completed, no fault, touchdowns detected, logs written, the CSV
//     log replays bit for bit;
//  2. one drive's replies cut at the first lift-off: the supervisor's damped landing
//     (Kp 0, its small Kd, no feed-forward, to every drive) is on the bus before touchdown.
#include <gtest/gtest.h>

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "springbok/firmware_app/can_frame.hpp"
#include "springbok/firmware_app/firmware_config.hpp"
#include "springbok/firmware_app/mit_codec.hpp"

extern char** environ;

namespace {

namespace fw = springbok::firmware_app;
using Clock = std::chrono::steady_clock;

const std::string kConfigDir = SPRINGBOK_CONFIG_DIR;
/// The firmware config both ends read; SPRINGBOK_E2E_FIRMWARE_CONFIG runs the tests
/// against another one (a candidate config, say), config/firmware.yaml otherwise.
std::string firmware_config() {
  const char* e = std::getenv("SPRINGBOK_E2E_FIRMWARE_CONFIG");
  return e && *e ? e : kConfigDir + "/firmware.yaml";
}
const std::string kLegSim = LEG_SIM_EXE;
const std::string kFirmwareApp = FIRMWARE_APP_EXE;

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// A child process with stdout and stderr in files.
struct Child {
  pid_t pid = -1;
  std::string out, err;
  Child(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path)
      : out(out_path), err(err_path) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ) != 0) pid = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Child() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
  /// Exit code, or -1 if it ran longer than timeout_s (then it is killed).
  int wait(double timeout_s) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < end) {
      int status = 0;
      if (::waitpid(pid, &status, WNOHANG) == pid) {
        pid = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1;
  }
  std::string stdout_text() const { return read_file(out); }
  std::string stderr_text() const { return read_file(err); }
};

struct TempDir {
  std::string path;
  TempDir() {
    char tmpl[] = "/tmp/springbok_e2e_XXXXXX";
    path = mkdtemp(tmpl);
  }
};

std::vector<std::string> files_with(const std::string& dir, const std::string& prefix, const std::string& suffix) {
  std::vector<std::string> out;
  if (DIR* d = opendir(dir.c_str())) {
    while (const dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n.rfind(prefix, 0) == 0 && n.size() > suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
        out.push_back(dir + "/" + n);
    }
    closedir(d);
  }
  return out;
}

/// The firmware's CSV log: header names to columns, rows as text fields.
struct Csv {
  std::map<std::string, std::size_t> col;
  std::vector<std::vector<std::string>> rows;
  const std::string& at(std::size_t row, const std::string& name) const { return rows[row][col.at(name)]; }
};
Csv read_csv(const std::string& path) {
  Csv c;
  std::ifstream f(path);
  std::string line;
  bool header = false;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;  // provenance lines
    std::vector<std::string> fields;
    std::stringstream s(line);
    std::string x;
    while (std::getline(s, x, ',')) fields.push_back(x);
    if (!header) {
      for (std::size_t i = 0; i < fields.size(); ++i) c.col[fields[i]] = i;
      header = true;
    } else {
      c.rows.push_back(fields);
    }
  }
  return c;
}

/// leg_sim serve on a free port, and the firmware binary against it.
struct E2eRun {
  TempDir dir;
  nlohmann::json serve;  ///< leg_sim serve's summary
  std::string firmware_out, firmware_err, serve_err;
  int firmware_rc = -1, serve_rc = -1;
  std::string csv, candump;

  /// `signal_in`: SIGTERM to the firmware once its CSV log has shown that phase (its
  /// name in the log) for `ticks_in_phase` ticks; empty: none.
  void run(const std::vector<std::string>& serve_extra, int jumps, const std::string& signal_in = "",
           int ticks_in_phase = 1) {
    std::vector<std::string> sargs = {kLegSim, "serve", "--config", kConfigDir + "/awesome_leg.yaml", "--socketcand", "0",
                                      "--firmware-config", firmware_config(), "--json", dir.path + "/serve.json"};
    sargs.insert(sargs.end(), serve_extra.begin(), serve_extra.end());
    Child server(sargs, dir.path + "/serve.out", dir.path + "/serve.err");
    ASSERT_GT(server.pid, 0);
    // Port 0: the server prints the port it got before it waits for its client.
    int port = 0;
    const std::regex listening(R"(listening on 127\.0\.0\.1:(\d+))");
    for (auto end = Clock::now() + std::chrono::seconds(30); Clock::now() < end && port == 0;) {
      std::smatch m;
      const std::string text = server.stdout_text();
      if (std::regex_search(text, m, listening)) port = std::stoi(m[1]);
      else std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_GT(port, 0) << "leg_sim serve printed no port: " << server.stderr_text();
    Child firmware({kFirmwareApp, "--config", firmware_config(), "--transport",
                    "socketcand:127.0.0.1:" + std::to_string(port) + ":can0", "--jumps", std::to_string(jumps),
                    "--lockstep", "--log-dir", dir.path},
                   dir.path + "/firmware.out", dir.path + "/firmware.err");
    ASSERT_GT(firmware.pid, 0);
    if (!signal_in.empty()) {
      const bool sent = signal_when_logged(firmware.pid, signal_in, ticks_in_phase);
      EXPECT_TRUE(sent) << "the firmware's log never showed " << ticks_in_phase << " ticks of " << signal_in;
      signalled_tick = sent ? last_logged_tick : -1;
    }
    // Generous wall-clock bounds: a few jumps take ~10-20 s of real time; these only
    // keep a hung run from hanging ctest.
    firmware_rc = firmware.wait(240);
    firmware_out = firmware.stdout_text();
    firmware_err = firmware.stderr_text();
    serve_rc = server.wait(30);  // it ends when the client disconnects
    serve_err = server.stderr_text();
    ASSERT_NE(firmware_rc, -1) << "firmware_app did not finish; stdout:\n" << firmware_out << "\nstderr:\n" << firmware_err;
    ASSERT_EQ(serve_rc, 0) << "leg_sim serve: " << serve_err;
    serve = nlohmann::json::parse(read_file(dir.path + "/serve.json"));
    const auto csvs = files_with(dir.path, "firmware_", ".csv"), logs = files_with(dir.path, "firmware_", ".log");
    ASSERT_EQ(csvs.size(), 1u) << "one CSV log per run in " << dir.path;
    ASSERT_EQ(logs.size(), 1u) << "one candump log per run in " << dir.path;
    csv = csvs[0];
    candump = logs[0];
  }
  long signalled_tick = -1;  ///< the log's last tick when the signal went (the firmware is a little further)
  long last_logged_tick = -1;

  /// Follows the firmware's CSV log as it is written (the writer drains every 2 ms; a
  /// row reaches the file within a few ticks) and sends SIGTERM once the phase column has
  /// read `phase` for `ticks` rows; false if the run ended (or 240 s passed) first.
  bool signal_when_logged(pid_t pid, const std::string& phase, int ticks) {
    std::string csv_path;
    std::size_t offset = 0;
    std::string pending;
    long phase_col = -1, tick_col = -1;
    int in_phase = 0;
    for (auto end = Clock::now() + std::chrono::seconds(240); Clock::now() < end;) {
      if (csv_path.empty()) {
        const auto csvs = files_with(dir.path, "firmware_", ".csv");
        if (!csvs.empty()) csv_path = csvs[0];
      }
      if (!csv_path.empty()) {
        std::ifstream f(csv_path);
        f.seekg(static_cast<std::streamoff>(offset));
        std::string chunk((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        offset += chunk.size();
        pending += chunk;
        for (std::size_t nl; (nl = pending.find('\n')) != std::string::npos; pending.erase(0, nl + 1)) {
          const std::string line = pending.substr(0, nl);
          if (line.empty() || line[0] == '#') continue;
          std::vector<std::string> fields;
          std::stringstream ss(line);
          for (std::string x; std::getline(ss, x, ',');) fields.push_back(x);
          if (phase_col < 0) {
            for (std::size_t i = 0; i < fields.size(); ++i) {
              if (fields[i] == "phase") phase_col = static_cast<long>(i);
              if (fields[i] == "tick") tick_col = static_cast<long>(i);
            }
            continue;
          }
          if (static_cast<long>(fields.size()) <= std::max(phase_col, tick_col)) continue;
          last_logged_tick = std::stol(fields[static_cast<std::size_t>(tick_col)]);
          in_phase = fields[static_cast<std::size_t>(phase_col)] == phase ? in_phase + 1 : 0;
          if (in_phase >= ticks) {
            ::kill(pid, SIGTERM);
            return true;
          }
        }
      }
      int status = 0;
      if (::waitpid(pid, &status, WNOHANG) == pid) return false;  // reaped here: wait() will not find it
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  }

  std::string where() const {
    return "\n(run directory " + dir.path + ")\nfirmware stdout:\n" + firmware_out + "\nfirmware stderr:\n" + firmware_err +
           "\nserve summary:\n" + serve.dump(1);
  }
};

struct Frame {
  std::int64_t t_us;
  fw::CanFrame f;
};
std::vector<Frame> read_candump(const std::string& path) {
  std::vector<Frame> out;
  std::ifstream f(path);
  std::string line;
  int n = 0;
  while (std::getline(f, line)) {
    ++n;
    std::string why;
    const auto c = fw::parse_candump_line(line, &why);
    EXPECT_TRUE(c.has_value()) << path << ":" << n << ": " << why;
    if (c) out.push_back({c->timestamp_us, c->frame});
  }
  return out;
}

TEST(e2e_firmware, ThreeJumpsOverSocketcand) {
  E2eRun r;
  r.run({}, 3);
  if (HasFatalFailure()) return;
  EXPECT_EQ(r.firmware_rc, 0) << r.where();
  EXPECT_NE(r.firmware_out.find("3 jump(s) completed"), std::string::npos) << r.where();

  // The simulator's truth: three flights, each ending in a touchdown, no fall.
  EXPECT_EQ(r.serve["jumps"], 3) << r.where();
  EXPECT_GE(r.serve["touchdowns"].get<int>(), 3) << r.where();
  EXPECT_FALSE(r.serve["fell"].get<bool>()) << r.where();
  EXPECT_EQ(r.serve["end_stop_hits"], 0) << r.where();
  EXPECT_EQ(r.serve["faults_seen"]["watchdog_trips"], 0) << r.where();
  // Damped commands (Kp 0, Kd > 0, no feed-forward) end the run: the parked leg, released
  // (docs/executive.md, "The controlled stop"); the supervisor's own damping, never.
  EXPECT_NE(r.firmware_out.find("damping frames sent 0"), std::string::npos) << r.where();
  EXPECT_EQ(r.serve["bus"]["errors_to_client"], 0) << r.where();
  EXPECT_EQ(r.serve["end_reason"], "client_disconnected") << r.where();

  // The firmware's log: no fault, no supervisor trip, three jumps, a detected
  // touchdown per jump (the executive's own estimate, from the drives' signals).
  const Csv c = read_csv(r.csv);
  ASSERT_GT(c.rows.size(), 1000u) << r.where();
  std::vector<double> touchdowns;
  for (std::size_t i = 0; i < c.rows.size(); ++i) {
    ASSERT_EQ(c.at(i, "fault"), "None") << "tick " << c.at(i, "tick") << r.where();
    ASSERT_EQ(c.at(i, "supervisor_trips"), "0") << "tick " << c.at(i, "tick") << r.where();
    const double td = std::stod(c.at(i, "last_touchdown_time_s"));
    if (td >= 0 && (touchdowns.empty() || td != touchdowns.back())) touchdowns.push_back(td);
  }
  EXPECT_EQ(c.at(c.rows.size() - 1, "jumps_completed"), "3") << r.where();
  EXPECT_EQ(touchdowns.size(), 3u) << "touchdowns detected by the executive" << r.where();

  // The frame log: every line candump-format; both drives commanded and answering.
  const std::vector<Frame> frames = read_candump(r.candump);
  ASSERT_GT(frames.size(), 4000u) << r.where();
  std::map<int, long> commands, replies;
  for (const Frame& f : frames) {
    if (f.f.id == 0 && f.f.dlc >= 6) ++replies[f.f.data[0]];
    else ++commands[static_cast<int>(f.f.id)];
  }
  EXPECT_GT(commands[1], 1000);
  EXPECT_GT(commands[2], 1000);
  EXPECT_GT(replies[1], 1000);
  EXPECT_GT(replies[2], 1000);

  // The replay of the CSV log: the executive again on the logged inputs, bit for bit.
  Child replay({kFirmwareApp, "replay", r.csv}, r.dir.path + "/replay.out", r.dir.path + "/replay.err");
  const int rc = replay.wait(120);
  EXPECT_EQ(rc, 0) << replay.stdout_text() << replay.stderr_text();
  EXPECT_NE(replay.stdout_text().find("bit-identical"), std::string::npos) << replay.stdout_text();
  if (!HasFailure()) std::system(("rm -rf " + r.dir.path).c_str());
}

// SIGTERM is the executive's controlled stop (docs/executive.md, "The controlled stop"),
// end to end: standing (no --jumps: the leg stands in Stance, its crouch) and in the
// flight of a jump. Either way the run exits 0 with no supervisor trip and no damping
// of its own on the bus; the simulator saw no end-stop hit and no fall; the firmware's
// log shows the leg parked (Park, then Passive) with the knee nearly straight.
void expect_parked_after_sigterm(E2eRun& r, int jumps_completed) {
  EXPECT_EQ(r.firmware_rc, 0) << r.where();
  EXPECT_NE(r.firmware_out.find("exit 0"), std::string::npos) << r.where();
  EXPECT_EQ(r.serve["end_stop_hits"], 0) << r.where();
  EXPECT_FALSE(r.serve["fell"].get<bool>()) << r.where();
  // Damped commands (Kp 0, Kd > 0, no feed-forward) end the run: the parked leg, released
  // (docs/executive.md, "The controlled stop"); the supervisor's own damping, never.
  EXPECT_NE(r.firmware_out.find("damping frames sent 0"), std::string::npos) << r.where();
  EXPECT_EQ(r.serve["faults_seen"]["watchdog_trips"], 0) << r.where();
  const Csv c = read_csv(r.csv);
  ASSERT_GT(c.rows.size(), 100u) << r.where();
  bool parked = false;
  for (std::size_t i = 0; i < c.rows.size(); ++i) {
    ASSERT_EQ(c.at(i, "fault"), "None") << "tick " << c.at(i, "tick") << r.where();
    ASSERT_EQ(c.at(i, "supervisor_trips"), "0") << "tick " << c.at(i, "tick") << r.where();
    parked |= c.at(i, "phase") == "Park";
  }
  EXPECT_TRUE(parked) << r.where();
  const std::size_t last = c.rows.size() - 1;
  EXPECT_EQ(c.at(last, "phase"), "Passive") << r.where();
  EXPECT_EQ(c.at(last, "jumps_completed"), std::to_string(jumps_completed)) << r.where();
  EXPECT_LT(std::abs(std::stod(c.at(last, "knee_q_rad"))), 0.5) << "parked standing, not folded" << r.where();
}

TEST(e2e_firmware, SigtermStandingParksTheLegAndExitsZero) {
  E2eRun r;
  r.run({}, 0, "Stance", 500);
  if (HasFatalFailure()) return;
  expect_parked_after_sigterm(r, 0);
  if (!HasFailure()) std::system(("rm -rf " + r.dir.path).c_str());
}

TEST(e2e_firmware, SigtermInFlightLandsRecoversParksAndExitsZero) {
  E2eRun r;
  r.run({}, 3, "Flight", 50);
  if (HasFatalFailure()) return;
  expect_parked_after_sigterm(r, 1);
  if (!HasFailure()) std::system(("rm -rf " + r.dir.path).c_str());
}

TEST(e2e_firmware, DriveRepliesCutInFlightGiveTheDampedLanding) {
  const fw::FirmwareConfig cfg = fw::load_firmware_config(firmware_config());
  const std::uint32_t cut_id = cfg.drives[1].id;  // the knee
  E2eRun r;
  r.run({"--cut-drive-replies", std::to_string(cut_id), "--cut-at", "flight"}, 3);
  if (HasFatalFailure()) return;

  // The cut happened in the first flight, and the supervisor tripped on the silence.
  ASSERT_FALSE(r.serve["cut"]["started_s"].is_null()) << "no lift-off: nothing was cut" << r.where();
  const double cut_s = r.serve["cut"]["started_s"];
  ASSERT_FALSE(r.serve["faults_seen"]["first_damped_time_s"].is_null()) << "no damped state on the bus" << r.where();
  const double damped_s = r.serve["faults_seen"]["first_damped_time_s"];
  // A damped state (either tier: the executive's own stale-reply fault after a few
  // ticks, or the supervisor's silence trip) was on the bus before the drives' own
  // 25 ms watchdog would have let the joints go limp.
  EXPECT_GT(damped_s, cut_s) << r.where();
  EXPECT_LE(damped_s - cut_s, 0.025) << r.where();
  EXPECT_EQ(r.serve["faults_seen"]["watchdog_trips"], 0) << r.where();
  // The damped landing: the flight's touchdown comes after the damping took over.
  ASSERT_GE(r.serve["jump_flights"].size(), 1u) << r.where();
  const double touchdown_s = r.serve["jump_flights"][0]["touchdown_s"];
  EXPECT_GT(touchdown_s, damped_s) << "the leg landed before the damping" << r.where();
  EXPECT_EQ(r.serve["jumps"], 1) << "no jump after the latch" << r.where();

  // The firmware: latched, fewer than three jumps, and it said so.
  const Csv c = read_csv(r.csv);
  ASSERT_FALSE(c.rows.empty());
  EXPECT_NE(c.at(c.rows.size() - 1, "supervisor_trips"), "0") << r.where();
  EXPECT_NE(c.at(c.rows.size() - 1, "jumps_completed"), "3") << r.where();

  // The damping frames on the bus (candump log). After the knee's last reply, the
  // commands to every drive turn into damping: Kp 0, no feed-forward (within one wire
  // count) and some Kd (the executive's own Fault damping may come first: tier 1); then
  // the supervisor's (tier 2), with its configured Kd, once the knee has been silent
  // for drive_silent_s: in lock-step one command per drive per tick, so after
  // 20 ms x 1 kHz = 20 commands (+-2 for where in the tick the silence starts and the
  // trip lands). From then on only the supervisor's damping, until motor mode is left.
  const std::vector<Frame> frames = read_candump(r.candump);
  std::size_t last_knee_reply = 0;
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (frames[i].f.id == cfg.host_id && frames[i].f.dlc >= 6 && frames[i].f.data[0] == cut_id) last_knee_reply = i;
  ASSERT_GT(last_knee_reply, 0u);
  const long silent_ticks = std::lround(cfg.supervisor.drive_silent_s * cfg.loop.rate_hz);
  for (int j = 0; j < 2; ++j) {
    const fw::DriveConfig& dc = cfg.drives[static_cast<std::size_t>(j)];
    const fw::DriveRanges& rg = dc.ranges;
    const double kd_count = (rg.kd_nm_s_per_rad.max - rg.kd_nm_s_per_rad.min) / 4095;
    const double tau_count = (rg.torque_nm.max - rg.torque_nm.min) / 4095;
    long n = 0, first_damped = -1, first_supervisor = -1, supervisor = 0, left_supervisor = 0;
    for (std::size_t i = last_knee_reply + 1; i < frames.size(); ++i) {
      const fw::CanFrame& f = frames[i].f;
      if (f.id != dc.id || f.dlc != 8 || fw::as_special(f)) continue;
      const fw::DriveCommand d = fw::decode_command(f, rg);
      const bool damped = d.kp_nm_per_rad == 0 && d.kd_nm_s_per_rad > 0 && std::abs(d.torque_ff_nm) <= tau_count;
      const bool by_supervisor =
          damped && std::abs(d.kd_nm_s_per_rad - cfg.supervisor.damping_kd_nm_s_per_rad) <= kd_count;
      if (damped && first_damped < 0) first_damped = n;
      if (by_supervisor && first_supervisor < 0) first_supervisor = n;
      if (first_supervisor >= 0) (by_supervisor ? supervisor : left_supervisor)++;
      ++n;
    }
    EXPECT_GE(first_damped, 0) << "drive " << dc.id << ": no damping frame" << r.where();
    EXPECT_LE(first_damped, 25) << "drive " << dc.id << ": not damped within the 25 ms watchdog" << r.where();
    EXPECT_GE(first_supervisor, silent_ticks - 2) << "drive " << dc.id << r.where();
    EXPECT_LE(first_supervisor, silent_ticks + 2) << "drive " << dc.id << r.where();
    EXPECT_GT(supervisor, 100) << "drive " << dc.id << ": the supervisor's damping frames" << r.where();
    EXPECT_EQ(left_supervisor, 0) << "drive " << dc.id << " left the damped state" << r.where();
  }
  if (!HasFailure()) std::system(("rm -rf " + r.dir.path).c_str());
}

}  // namespace
