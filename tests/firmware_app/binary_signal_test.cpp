// The real firmware_app binary, its signal path end to end: against a socketcand server
// whose two drives answer every command (standing still), SIGTERM mid-run makes it damp
// every drive, wait for rest, exit motor mode and exit 0, and the candump log shows it.
#include <arpa/inet.h>
#include <dirent.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "fake_drives.hpp"
#include "springbok/firmware_app/socketcand.hpp"

namespace springbok::firmware_app {
namespace {

using testing::is_damping;
using testing::test_config;

// socketcand server with two standing drives (the thrust table's start pose).
class StandingDrives {
 public:
  StandingDrives() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    ::listen(fd_, 1);
    socklen_t len = sizeof a;
    getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port = ntohs(a.sin_port);
    thread_ = std::thread([this] { serve(); });
  }
  ~StandingDrives() {
    stop_ = true;
    thread_.join();
    ::close(fd_);
  }
  int port = 0;
  std::atomic<int> commands{0};

 private:
  static void put(int fd, const std::string& s) { ::send(fd, s.data(), s.size(), MSG_NOSIGNAL); }
  void serve() {
    pollfd p{fd_, POLLIN, 0};
    while (!stop_ && poll(&p, 1, 20) <= 0) {
    }
    if (stop_) return;
    const int c = ::accept(fd_, nullptr, nullptr);
    put(c, "< hi >");
    SocketcandFramer framer;
    char buf[4096];
    const FirmwareConfig& cfg = test_config();
    while (!stop_) {
      pollfd q{c, POLLIN, 0};
      if (poll(&q, 1, 5) <= 0) continue;
      const ssize_t n = ::recv(c, buf, sizeof buf, 0);
      if (n <= 0) break;
      std::string_view rest(buf, static_cast<std::size_t>(n));
      while (!rest.empty()) {
        rest.remove_prefix(framer.feed(rest));
        if (framer.message().empty()) continue;
        const auto m = parse_socketcand_message(framer.message());
        framer.clear_message();
        if (!m) continue;
        if (m->kind == SocketcandMessage::Kind::kOpen || m->kind == SocketcandMessage::Kind::kRawMode) put(c, "< ok >");
        if (m->kind != SocketcandMessage::Kind::kSend) continue;
        for (int j = 0; j < 2; ++j)
          if (m->frame.id == cfg.drives[j].id) {
            ++commands;
            DriveReply r{static_cast<std::uint8_t>(cfg.drives[j].id), j == 0 ? 0.05 : -0.39, 0.0, 0.0, true, 51.0};
            put(c, format_socketcand_frame(encode_reply(r.drive_id, r, cfg.drives[j].ranges, cfg.host_id), 1));
          }
      }
    }
    ::close(c);
  }
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::thread thread_;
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

TEST(FirmwareBinary, SigtermDampsEveryDriveThenExitsMotorModeAndExitsZero) {
  StandingDrives server;
  char tmpl[] = "/tmp/springbok_fw_sig_XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  const std::string out_path = dir + "/stdout.txt";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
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
  // Let it run a few hundred ticks (both drives commanded each tick), then SIGTERM.
  for (int i = 0; i < 6000 && server.commands < 600; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GE(server.commands.load(), 600) << "the firmware did not start commanding the drives";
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
    FAIL() << "firmware_app did not exit within 60 s of SIGTERM";
  }
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), exit_code::kOk);
  std::ifstream out(out_path);
  const std::string text((std::istreambuf_iterator<char>(out)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("exit 0"), std::string::npos) << text;

  // The frame log: the last commands to each drive are the supervisor's damping (at
  // least the 200 ms rest), then exit motor mode.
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
    std::size_t damped = 0;
    for (std::size_t i = to[j].size() - 1; i-- > 0 && is_damping(to[j][i], j);) ++damped;
    EXPECT_GE(damped, 200u) << "joint " << j;
    EXPECT_EQ(as_special(to[j].front()), std::nullopt);  // the probe came first, not motor mode
  }
  std::system(("rm -rf " + dir).c_str());
}

}  // namespace
}  // namespace springbok::firmware_app
