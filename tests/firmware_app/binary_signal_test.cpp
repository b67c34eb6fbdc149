// The real firmware_app binary, its signal path end to end: against a socketcand server
// whose two drives answer every command (standing still), SIGTERM mid-run makes it damp
// every drive, wait for rest, exit motor mode and exit 0, and the candump log shows it.
#include <arpa/inet.h>
#include <dirent.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <chrono>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "fake_drives.hpp"
#include "springbok/firmware_app/controller.hpp"
#include "springbok/firmware_app/run_log.hpp"
#include "springbok/firmware_app/socketcand.hpp"
#include "socketcand_server.hpp"

namespace springbok::firmware_app {
namespace {

using testing::is_damping;
using testing::test_config;

// socketcand server with two standing drives (the thrust table's start pose).
class StandingDrives {
 public:
  StandingDrives()
      : server_({}, [this](const CanFrame& f, const auto& reply) {
          const FirmwareConfig& cfg = test_config();
          for (int j = 0; j < 2; ++j)
            if (f.id == cfg.drives[j].id) {
              ++commands;
              DriveReply r{static_cast<std::uint8_t>(cfg.drives[j].id), j == 0 ? 0.05 : -0.39, 0.0, 0.0, true, 51.0};
              reply(format_socketcand_frame(encode_reply(r.drive_id, r, cfg.drives[j].ranges, cfg.host_id), 1));
            }
        }),
        port(server_.port()) {}
  std::atomic<int> commands{0};  // before server_: its thread may count at once

 private:
  springbok::testing::SocketcandServer server_;

 public:
  const int port;
};

std::string only_file(const std::string& dir, const std::string& suffix) {
  std::string found;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n.size() > suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0) found = dir + "/" + n;
    }
    closedir(d);
  }
  return found;
}

// Runs the binary in lockstep against `server` with its logs in `dir` and its stdout in
// `out_path`, a few hundred ticks (both drives commanded each tick), then SIGTERM; its
// exit code, -1 (with a test failure) if it did not start commanding or did not exit.
int run_until_sigterm(StandingDrives& server, const std::string& dir, const std::string& out_path) {
  const pid_t pid = fork();
  if (pid < 0) {
    ADD_FAILURE() << "fork failed";
    return -1;
  }
  if (pid == 0) {
    freopen(out_path.c_str(), "w", stdout);
    const std::string transport = "socketcand:127.0.0.1:" + std::to_string(server.port) + ":can0";
    const char* argv[] = {
#ifdef FIRMWARE_APP_LAUNCHER
        FIRMWARE_APP_LAUNCHER,  // a cross build: the emulator runs the target's binary
#endif
        FIRMWARE_APP_EXE, "--config", SPRINGBOK_CONFIG_DIR "/firmware.yaml", "--transport", transport.c_str(),
        "--lockstep", "--log-dir", dir.c_str(), nullptr};
    execv(argv[0], const_cast<char* const*>(argv));
    _exit(127);
  }
  for (int i = 0; i < 6000 && server.commands < 600; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (server.commands < 600) ADD_FAILURE() << "the firmware did not start commanding the drives";
  kill(pid, SIGTERM);
  int status = 0;
  pid_t done = 0;
  for (int i = 0; i < 6000 && done == 0; ++i) {
    done = waitpid(pid, &status, WNOHANG);
    if (done == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (done == 0) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    ADD_FAILURE() << "firmware_app did not exit within 60 s of SIGTERM";
    return -1;
  }
  if (!WIFEXITED(status)) ADD_FAILURE() << "firmware_app was killed by a signal";
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(FirmwareBinary, SigtermIsTheExecutivesControlledStopThenExitsMotorModeAndExitsZero) {
  StandingDrives server;
  char tmpl[] = "/tmp/springbok_fw_sig_XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string dir = tmpl;
  const std::string out_path = dir + "/stdout.txt";
  EXPECT_EQ(run_until_sigterm(server, dir, out_path), exit_code::kOk);
  std::ifstream out(out_path);
  const std::string text((std::istreambuf_iterator<char>(out)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("exit 0"), std::string::npos) << text;
  EXPECT_NE(text.find("damping frames sent 0"), std::string::npos) << "the supervisor's damping was not needed: " << text;

  // The frame log: after the signal the executive parks the leg (docs/executive.md, "The
  // controlled stop": the settle gains hold the park pose, then kp and the feed-forward
  // fade to zero), so the last command to each drive has kp 0 and no feed-forward (within
  // one wire step), one before it still some stiffness; then exit motor mode.
  const std::string log = only_file(dir, ".log");
  ASSERT_FALSE(log.empty());
  std::ifstream in(log);
  std::array<std::vector<CanFrame>, 2> to;
  for (std::string line; std::getline(in, line);) {
    const auto p = parse_candump_line(line);
    ASSERT_TRUE(p) << line;
    for (int j = 0; j < 2; ++j)
      if (!p->is_error && p->frame.id == test_config().drives[j].id) to[j].push_back(p->frame);
  }
  for (int j = 0; j < 2; ++j) {
    ASSERT_GT(to[j].size(), 300u);
    EXPECT_EQ(as_special(to[j].back()), SpecialCommand::kExitMotorMode);
    const DriveRanges& r = test_config().drives[j].ranges;
    const DriveCommand last = decode_command(to[j][to[j].size() - 2], r);
    EXPECT_EQ(last.kp_nm_per_rad, 0.0) << "joint " << j;
    EXPECT_LE(std::abs(last.torque_ff_nm), (r.torque_nm.max - r.torque_nm.min) / 4095) << "joint " << j;
    bool held = false;
    for (const CanFrame& f : to[j])
      held |= !as_special(f) && decode_command(f, r).kp_nm_per_rad >= 0.9 * 300.0;  // the settle gains (executive.yaml)
    EXPECT_TRUE(held) << "joint " << j << ": never held at the settle gains";
    EXPECT_EQ(as_special(to[j].front()), std::nullopt);  // the probe came first, not motor mode
  }
  std::system(("rm -rf " + dir).c_str());
}

// Runs the binary with `args` to its end; its exit code, stdout and stderr in `out`.
int run_firmware(const std::vector<std::string>& args, const std::string& dir, std::string& out) {
  const std::string out_path = dir + "/run_out.txt";
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    freopen(out_path.c_str(), "w", stdout);
    dup2(fileno(stdout), fileno(stderr));
    std::vector<const char*> argv;
#ifdef FIRMWARE_APP_LAUNCHER
    argv.push_back(FIRMWARE_APP_LAUNCHER);
#endif
    argv.push_back(FIRMWARE_APP_EXE);
    for (const std::string& a : args) argv.push_back(a.c_str());
    argv.push_back(nullptr);
    execv(argv[0], const_cast<char* const*>(argv.data()));
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  std::ifstream in(out_path);
  out.assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct TempDir {
  std::string path;
  TempDir() {
    char tmpl[] = "/tmp/springbok_fw_bin_XXXXXX";
    // A constructor cannot ASSERT: the exception fails the test that made it.
    if (!mkdtemp(tmpl)) throw std::runtime_error(std::string("mkdtemp /tmp/springbok_fw_bin_XXXXXX: ") + std::strerror(errno));
    path = tmpl;
  }
  ~TempDir() { std::system(("rm -rf " + path).c_str()); }
};

// A start-up failure's log (header and end record, no rows) verifies nothing: exit 2,
// "nothing to replay" (was: "0 ticks, outputs bit-identical", exit 0).
TEST(FirmwareBinary, ReplayOfALogWithoutTicksVerifiesNothing) {
  TempDir dir;
  const std::string csv = dir.path + "/firmware_empty.csv";
  std::ofstream(csv) << "# springbok firmware_app run log\n" << csv_header() << "\n" << kEndRecordPrefix
                     << "0 ticks written, 0 tick records dropped\n";
  std::string out;
  EXPECT_EQ(run_firmware({"replay", csv}, dir.path, out), 2) << out;
  EXPECT_NE(out.find("firmware_empty.csv: nothing to replay"), std::string::npos) << out;
  EXPECT_EQ(out.find("bit-identical"), std::string::npos) << out;
}

// A log whose writer dropped its last tick records has no gap and as many rows as its
// end record's N, yet the run is not all there: the replay compares the rows it has and
// says "incomplete", exit 2 (was: "N ticks, outputs bit-identical", exit 0).
TEST(FirmwareBinary, ReplayOfALogWhoseWriterDroppedTicksIsIncomplete) {
  StandingDrives server;
  TempDir dir;
  ASSERT_EQ(run_until_sigterm(server, dir.path, dir.path + "/stdout.txt"), exit_code::kOk);
  const std::string csv = only_file(dir.path, ".csv");
  ASSERT_FALSE(csv.empty());
  std::string out;
  ASSERT_EQ(run_firmware({"replay", csv}, dir.path, out), 0) << out;  // as written: complete
  EXPECT_NE(out.find("outputs bit-identical"), std::string::npos) << out;
  // The end record as a writer whose ring overflowed in the last 500 ticks writes it.
  std::ifstream in(csv);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const std::string complete = " 0 tick records dropped\n";
  ASSERT_GE(text.size(), complete.size());
  ASSERT_EQ(text.compare(text.size() - complete.size(), complete.size(), complete), 0) << text.substr(text.rfind('#'));
  text.replace(text.size() - complete.size(), complete.size(), " 500 tick records dropped\n");
  std::ofstream(csv) << text;
  EXPECT_EQ(run_firmware({"replay", csv}, dir.path, out), 2) << out;
  EXPECT_NE(out.find("incomplete: the writer dropped 500 tick records"), std::string::npos) << out;
  EXPECT_NE(out.find("logged ticks replay identical"), std::string::npos) << out;
  EXPECT_EQ(out.find("bit-identical"), std::string::npos) << out;
}

// The committed config with `from` replaced by `to` and its relative paths made absolute,
// written into `dir`. A `from` not in the file throws (failing the test): the edit the
// test relies on (e.g. a shorter timeout) would silently not be made.
std::string edited_config(const std::string& dir, const std::string& from, const std::string& to) {
  std::ifstream in(SPRINGBOK_CONFIG_DIR "/firmware.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const std::string key : {"leg_config: ", "executive_config: "}) {
    const auto at = text.find("\n" + key);
    if (at == std::string::npos) throw std::runtime_error("edited_config: no '" + key + "' line in firmware.yaml");
    text.insert(at + 1 + key.size(), SPRINGBOK_CONFIG_DIR "/");
  }
  const auto at = text.find(from);
  if (at == std::string::npos)
    throw std::runtime_error("edited_config: '" + from + "' is not in " SPRINGBOK_CONFIG_DIR "/firmware.yaml");
  text.replace(at, from.size(), to);
  const std::string path = dir + "/firmware.yaml";
  std::ofstream(path) << text;
  return path;
}

bool exists(const std::string& path) {
  struct stat st{};
  return stat(path.c_str(), &st) == 0;
}

// A bus that cannot be opened exits 7 (documented: the bus could not be opened) naming
// the interface or server, and leaves no empty log directory (was: exit 1, "internal error").
TEST(FirmwareBinary, ABusThatCannotBeOpenedExitsSevenAndCreatesNoLogDir) {
  TempDir dir;
  const std::string logs = dir.path + "/logs";
  std::string out;
  // This machine's kernel has no AF_CAN: the socket cannot be made; on a CAN kernel
  // nocan0 does not exist. Either way the bus does not open.
  EXPECT_EQ(run_firmware({"--config", SPRINGBOK_CONFIG_DIR "/firmware.yaml", "--transport", "socketcan:nocan0", "--log-dir", logs},
                         dir.path, out),
            exit_code::kBusFailed)
      << out;
  EXPECT_NE(out.find("socketcan nocan0"), std::string::npos) << out;
  EXPECT_FALSE(exists(logs)) << out;
  // A refused socketcand connection (a port just released: nothing listens), retried
  // for the config's connect_timeout_s, shortened here to 0.2 s.
  const int sock = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(sock, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(sock, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  ASSERT_EQ(getsockname(sock, reinterpret_cast<sockaddr*>(&a), &len), 0);
  const int port = ntohs(a.sin_port);
  close(sock);
  const std::string config = edited_config(dir.path, "connect_timeout_s: 10.0", "connect_timeout_s: 0.2");
  EXPECT_EQ(run_firmware({"--config", config, "--transport", "socketcand:127.0.0.1:" + std::to_string(port) + ":can0", "--log-dir", logs},
                         dir.path, out),
            exit_code::kBusFailed)
      << out;
  EXPECT_NE(out.find("cannot connect"), std::string::npos) << out;
  EXPECT_FALSE(exists(logs)) << out;
}

// A log directory that cannot be made is a bad --log-dir, exit 2 (docs/firmware.md,
// --help, firmware_app(1)), not 6: exit 6 is for log files that could not be created or
// written. Here an ancestor of the directory is a regular file, for any user (root too);
// the bus opens first (a socketcand server), nothing is started.
TEST(FirmwareBinary, ALogDirectoryThatCannotBeMadeExitsTwo) {
  StandingDrives server;
  TempDir dir;
  std::ofstream(dir.path + "/a_file") << "not a directory\n";
  const std::string logs = dir.path + "/a_file/logs";
  std::string out;
  EXPECT_EQ(run_firmware({"--config", SPRINGBOK_CONFIG_DIR "/firmware.yaml", "--transport",
                          "socketcand:127.0.0.1:" + std::to_string(server.port) + ":can0", "--lockstep", "--log-dir", logs},
                         dir.path, out),
            2)
      << out;
  EXPECT_NE(out.find("--log-dir: cannot create directory " + logs), std::string::npos) << out;
  EXPECT_EQ(server.commands.load(), 0) << "nothing commanded";
}

// replay --candump of a cut or garbled frame log: exit 2 naming the file and the line
// (was: exit 1). A cut line could still parse, with fewer data bytes.
TEST(FirmwareBinary, ReplayOfACutOrGarbledCandumpLogNamesFileAndLine) {
  TempDir dir;
  const std::string good = "(1.000000) can0 001#7FFF7FF000000000\n(1.000100) can0 000#017FFF7FF000\n";
  const std::string cut = dir.path + "/cut.log", garbled = dir.path + "/garbled.log";
  std::ofstream(cut) << good << "(1.000200) can0 002#7FFF7F";
  std::ofstream(garbled) << good << "(1.000200) can0 00Z#7FFF\n";
  std::string out;
  EXPECT_EQ(run_firmware({"replay", "--candump", cut}, dir.path, out), 2) << out;
  EXPECT_NE(out.find("cut.log:3: the line has no line end"), std::string::npos) << out;
  EXPECT_EQ(run_firmware({"replay", "--candump", garbled}, dir.path, out), 2) << out;
  EXPECT_NE(out.find("garbled.log:3: "), std::string::npos) << out;
  // The whole log decodes, exit 0.
  std::ofstream(cut) << good;
  EXPECT_EQ(run_firmware({"replay", "--candump", cut}, dir.path, out), 0) << out;
  EXPECT_NE(out.find("2 frames: 1 commands, 1 replies"), std::string::npos) << out;
}

}  // namespace
}  // namespace springbok::firmware_app
