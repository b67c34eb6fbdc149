// The socketcand server of `leg_sim serve`, driven by a scripted TCP client on the
// loopback interface: handshake, frames both ways, errors for everything out of order
// or malformed, one client at a time, disconnects, and 1e5 random lines without a crash.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <random>
#include <string>
#include <vector>

#include "springbok/firmware_app/socketcand.hpp"
#include "springbok/sim/socketcand_server.hpp"

namespace {

namespace fw = springbok::firmware_app;
using springbok::sim::SocketcandServer;

/// The test's side of the TCP connection: writes text, reads whole `< .. >` messages.
class Client {
 public:
  explicit Client(std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    // The kernel completes the handshake from the listen backlog: no accept needed yet.
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    const int one = 1;  // as the firmware's client: no Nagle delay on small messages
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  ~Client() { close(); }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  bool connected() const { return connected_; }
  void write(const std::string& s) {
    std::size_t done = 0;
    while (done < s.size()) {
      const ssize_t n = ::send(fd_, s.data() + done, s.size() - done, MSG_NOSIGNAL);
      ASSERT_GT(n, 0);
      done += static_cast<std::size_t>(n);
    }
  }
  /// The next message, or "" if none arrives within timeout_ms.
  std::string read_message(int timeout_ms = 2000) {
    while (true) {
      if (pos_ < len_) {
        pos_ += framer_.feed(std::string_view(buf_ + pos_, len_ - pos_));
        if (!framer_.message().empty()) {
          std::string m(framer_.message());
          framer_.clear_message();
          return m;
        }
        continue;
      }
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, timeout_ms) <= 0) return "";
      const ssize_t n = ::recv(fd_, buf_, sizeof buf_, 0);
      if (n <= 0) return "";
      pos_ = 0;
      len_ = static_cast<std::size_t>(n);
    }
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
  fw::SocketcandFramer framer_;
  char buf_[8192];
  std::size_t pos_ = 0, len_ = 0;
};

/// Polls the server until it has handled what the client sent (the loopback delivers
/// at once; the bound only keeps a broken server from hanging the test).
std::vector<fw::CanFrame> pump(SocketcandServer& s, int polls = 3) {
  std::vector<fw::CanFrame> frames;
  for (int i = 0; i < polls; ++i) s.poll(0.05, frames);
  return frames;
}

/// A connected, greeted client in raw mode.
struct Session {
  SocketcandServer server{"can0", 0};
  Client client{server.port()};
  Session(bool raw = true) {
    EXPECT_TRUE(client.connected());
    EXPECT_TRUE(server.accept_client(2.0));
    EXPECT_EQ(client.read_message(), "< hi >");
    if (!raw) return;
    client.write("< open can0 >");
    pump(server, 1);
    EXPECT_EQ(client.read_message(), "< ok >");
    client.write("< rawmode >");
    pump(server, 1);
    EXPECT_EQ(client.read_message(), "< ok >");
  }
};

bool is_error(const std::string& m) { return m.rfind("< error ", 0) == 0; }

TEST(SocketcandServer, PicksAFreePortAndGreets) {
  Session s(false);
  EXPECT_GT(s.server.port(), 0);
  EXPECT_TRUE(s.server.connected());
  EXPECT_FALSE(s.server.raw_mode());
}

TEST(SocketcandServer, FramesBothWaysInRawMode) {
  Session s;
  s.client.write("< send 1 8 FF FF ff ff FF FF FF FC >< send 7ff 0 >\n< send 2 3 1 a0 B >");
  const auto frames = pump(s.server);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].id, 1u);
  EXPECT_EQ(frames[0].dlc, 8);
  EXPECT_EQ(frames[0].data[7], 0xFC);
  EXPECT_EQ(frames[1].id, 0x7FFu);
  EXPECT_EQ(frames[1].dlc, 0);
  EXPECT_EQ(frames[2].dlc, 3);
  EXPECT_EQ(frames[2].data[1], 0xA0);
  EXPECT_EQ(frames[2].data[2], 0x0B);

  fw::CanFrame reply;
  reply.id = 0;
  reply.dlc = 7;
  reply.data = {2, 0x80, 0x01, 0x7F, 0xF8, 0x00, 0xCC, 0};
  ASSERT_TRUE(s.server.send_frame(reply, 12'345'678));
  const std::string m = s.client.read_message();
  EXPECT_EQ(m, "< frame 0 12.345678 0280017FF800CC >");
  const auto parsed = fw::parse_socketcand_message(m);
  ASSERT_TRUE(parsed.has_value());
  EXPECT_EQ(parsed->frame, reply);
  EXPECT_EQ(parsed->timestamp_us, 12'345'678);
  EXPECT_EQ(s.server.frames_received(), 3);
  EXPECT_EQ(s.server.frames_sent(), 1);
}

TEST(SocketcandServer, OutOfOrderAndMalformedMessagesAreRefused) {
  Session s(false);
  fw::CanFrame f;
  f.dlc = 1;
  // Before raw mode a frame is not delivered (the client has not opened the bus).
  EXPECT_TRUE(s.server.send_frame(f, 0));
  for (const char* bad : {"< send 1 1 00 >", "< rawmode >", "< open can1 >", "< open >", "< hello >"}) {
    s.client.write(bad);
    EXPECT_TRUE(pump(s.server, 1).empty()) << bad;
    EXPECT_TRUE(is_error(s.client.read_message())) << bad;
  }
  s.client.write("< open can0 >");
  pump(s.server, 1);
  EXPECT_EQ(s.client.read_message(), "< ok >");
  s.client.write("< open can0 >");
  pump(s.server, 1);
  EXPECT_TRUE(is_error(s.client.read_message()));  // already open
  s.client.write("< rawmode >");
  pump(s.server, 1);
  EXPECT_EQ(s.client.read_message(), "< ok >");
  for (const char* bad : {"< send 800 1 00 >", "< send 1 9 0 0 0 0 0 0 0 0 0 >", "< send 1 2 00 >", "< send 1 1 100 >",
                          "< send x 1 00 >", "< send 1 1 0g >", "< frame 1 0.000000 00 >", "< hi >", "< >",
                          "< send 1 1 00 < send 1 1 00 >"}) {
    s.client.write(bad);
    EXPECT_TRUE(pump(s.server, 1).empty()) << bad;
    const std::string answer = s.client.read_message();
    EXPECT_TRUE(is_error(answer)) << bad << " -> " << answer;
    EXPECT_TRUE(fw::parse_socketcand_message(answer).has_value()) << "the error must itself be well framed: " << answer;
  }
  // An over-long message is dropped whole, and the stream resynchronises at the next '<'.
  std::string overlong = "< send 1 1 ";
  overlong.append(1000, '0');
  overlong += " >< send 5 1 AA >";
  s.client.write(overlong);
  const auto frames = pump(s.server);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].id, 5u);
  EXPECT_TRUE(is_error(s.client.read_message()));
  EXPECT_TRUE(s.server.connected());
}

TEST(SocketcandServer, OneClientAtATimeAndDisconnectIsSeen) {
  Session s;
  Client second(s.server.port());
  ASSERT_TRUE(second.connected());
  pump(s.server, 1);
  EXPECT_TRUE(is_error(second.read_message()));  // told it is busy, then closed
  EXPECT_TRUE(s.server.connected());
  s.client.close();
  std::vector<fw::CanFrame> frames;
  bool still = true;
  for (int i = 0; i < 20 && still; ++i) still = s.server.poll(0.05, frames);
  EXPECT_FALSE(still);
  EXPECT_FALSE(s.server.connected());
  EXPECT_FALSE(s.server.send_frame(fw::CanFrame{}, 0));
  // A new client can connect after the first has gone.
  Client third(s.server.port());
  ASSERT_TRUE(s.server.accept_client(2.0));
  EXPECT_EQ(third.read_message(), "< hi >");
}

// 1e5 random lines: half of them valid sends (random id, dlc, bytes, spacing and case),
// half random bytes (any value but the brackets) inside < >. Each line is one message,
// so the server must deliver exactly the valid frames, in order, and answer every other
// line with exactly one error, staying connected throughout.
TEST(SocketcandServer, FuzzedLinesNeverCrashAndEveryLineGetsItsAnswer) {
  Session s;
  std::mt19937_64 rng(20261214);
  const char* hex = "0123456789abcdefABCDEF";
  auto spaces = [&] { return std::string(1 + rng() % 3, ' '); };
  auto hex_digits = [&](std::uint32_t v, int min_digits) {
    char b[16];
    std::snprintf(b, sizeof b, (rng() % 2) ? "%0*x" : "%0*X", min_digits, v);
    return std::string(b);
  };
  constexpr int kLines = 100000, kBatch = 200;
  std::vector<fw::CanFrame> expected, got;
  long expected_errors = 0, errors = 0;
  for (int done = 0; done < kLines; done += kBatch) {
    std::string batch;
    for (int i = 0; i < kBatch; ++i) {
      if (rng() % 2) {
        fw::CanFrame f;
        f.id = static_cast<std::uint32_t>(rng() % 0x800);
        f.dlc = static_cast<std::uint8_t>(rng() % 9);
        std::string line = "<";
        line += spaces() + "send" + spaces() + hex_digits(f.id, 1 + rng() % 3) + spaces() + std::to_string(f.dlc);
        for (int b = 0; b < f.dlc; ++b) {
          f.data[b] = static_cast<std::uint8_t>(rng());
          line += spaces() + hex_digits(f.data[b], 1 + rng() % 2);
        }
        batch += line + spaces() + ">\n";
        expected.push_back(f);
      } else {
        std::string line = "<";
        const int n = static_cast<int>(rng() % 60);
        for (int k = 0; k < n; ++k) {
          char c = static_cast<char>(rng() % 256);
          if (c == '<' || c == '>') c = hex[rng() % 22];
          line += c;
        }
        // Random bytes could spell a valid message only by extreme luck; such a line
        // would be a frame or an ok, and the counts below would say so.
        batch += line + ">\n";
        ++expected_errors;
      }
    }
    s.client.write(batch);
    // Read every answer of this batch before the next (the server blocks on a full socket).
    std::vector<fw::CanFrame> frames;
    while (got.size() + frames.size() < expected.size() || errors < expected_errors) {
      ASSERT_TRUE(s.server.poll(0.2, frames)) << "server dropped the client";
      std::string m;
      while (errors < expected_errors && !(m = s.client.read_message(0)).empty()) {
        ASSERT_TRUE(is_error(m)) << m;
        ++errors;
      }
      if (got.size() + frames.size() >= expected.size() && errors < expected_errors) {
        m = s.client.read_message(1000);
        ASSERT_FALSE(m.empty()) << "an error answer is missing";
        ASSERT_TRUE(is_error(m)) << m;
        ++errors;
      }
    }
    got.insert(got.end(), frames.begin(), frames.end());
  }
  EXPECT_EQ(got, expected);
  EXPECT_EQ(errors, expected_errors);
  EXPECT_EQ(s.server.errors_sent(), expected_errors);
  EXPECT_TRUE(s.server.connected());
  EXPECT_TRUE(s.server.raw_mode());
  EXPECT_GE(expected.size() + static_cast<std::size_t>(expected_errors), static_cast<std::size_t>(kLines));
}

// Raw random bytes, brackets, NULs and over-long runs included: the framing is anyone's
// guess, but the server must stay up and resynchronise on the next clean message.
TEST(SocketcandServer, RandomBytesThenACleanMessageGetsThrough) {
  Session s;
  std::mt19937_64 rng(7);
  for (int chunk = 0; chunk < 500; ++chunk) {
    std::string bytes(1 + rng() % 400, '\0');
    for (char& c : bytes) c = static_cast<char>(rng() % 256);
    s.client.write(bytes);
    pump(s.server, 1);
    while (!s.client.read_message(0).empty()) {
    }
    ASSERT_TRUE(s.server.connected());
  }
  s.client.write("> < send 3 1 5A >");
  std::vector<fw::CanFrame> frames;
  for (int i = 0; i < 10 && frames.empty(); ++i) {
    while (!s.client.read_message(0).empty()) {
    }
    s.server.poll(0.05, frames);
  }
  // Random bytes may have spelled a frame or two by luck; the clean one arrives last.
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.back().id, 3u);
  EXPECT_EQ(frames.back().data[0], 0x5A);
}

}  // namespace
