#include "springbok/sim/socketcand_server.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <optional>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdexcept>
#include <sys/socket.h>
#include <unistd.h>

namespace springbok::sim {

namespace fw = springbok::firmware_app;

namespace {
[[noreturn]] void sys_fail(const std::string& what, std::uint16_t port) {
  throw std::runtime_error("socketcand server on 127.0.0.1:" + std::to_string(port) + ": " + what + ": " +
                           std::strerror(errno));
}

timespec to_timespec(double s) {
  if (!(s > 0)) return timespec{0, 0};
  const double whole = std::floor(s);
  return timespec{static_cast<time_t>(whole), static_cast<long>((s - whole) * 1e9)};
}
}  // namespace

SocketcandServer::SocketcandServer(std::string bus_name, std::uint16_t port) : bus_name_(std::move(bus_name)), port_(port) {
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listen_fd_ < 0) sys_fail("socket", port);
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    const int e = errno;
    ::close(listen_fd_);
    errno = e;
    sys_fail("bind", port);
  }
  if (::listen(listen_fd_, 4) != 0) {
    const int e = errno;
    ::close(listen_fd_);
    errno = e;
    sys_fail("listen", port);
  }
  socklen_t len = sizeof a;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
}

SocketcandServer::~SocketcandServer() {
  drop_client();
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

void SocketcandServer::drop_client() {
  if (client_fd_ >= 0) ::close(client_fd_);
  client_fd_ = -1;
  open_ = raw_mode_ = false;
  framer_ = fw::SocketcandFramer{};
}

bool SocketcandServer::accept_client(double timeout_s) {
  if (connected()) return true;
  pollfd p{listen_fd_, POLLIN, 0};
  const timespec ts = to_timespec(timeout_s);
  if (::ppoll(&p, 1, &ts, nullptr) <= 0) return false;
  const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
  if (fd < 0) return false;
  const int one = 1;
  // Two small frames a millisecond each way: Nagle's algorithm would hold them back.
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  client_fd_ = fd;
  return write_all("< hi >");
}

bool SocketcandServer::write_all(std::string_view text) {
  std::size_t done = 0;
  while (client_fd_ >= 0 && done < text.size()) {
    const ssize_t n = ::send(client_fd_, text.data() + done, text.size() - done, MSG_NOSIGNAL);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
      // The client does not read: wait a while for room, then give it up.
      pollfd p{client_fd_, POLLOUT, 0};
      const timespec ts{2, 0};
      if (::ppoll(&p, 1, &ts, nullptr) <= 0) drop_client();
    } else {
      drop_client();
    }
  }
  return client_fd_ >= 0;
}

void SocketcandServer::refuse(const std::string& why) {
  ++errors_sent_;
  // Brackets inside the answer would end it early on the client's framer.
  std::string text = why;
  for (char& c : text)
    if (c == '<' || c == '>') c = c == '<' ? '[' : ']';
  write_all("< error " + text + " >");
}

void SocketcandServer::handle(std::string_view message, std::vector<fw::CanFrame>& frames) {
  using Kind = fw::SocketcandMessage::Kind;
  std::string why;
  const std::optional<fw::SocketcandMessage> m = fw::parse_socketcand_message(message, &why);
  if (!m) return refuse(why);
  switch (m->kind) {
    case Kind::kOpen:
      if (open_) refuse("bus already open");
      else if (m->text != bus_name_) refuse("no bus " + m->text + " here (this server has " + bus_name_ + ")");
      else {
        open_ = true;
        write_all("< ok >");
      }
      break;
    case Kind::kRawMode:
      if (!open_) refuse("rawmode before open " + bus_name_);
      else {
        raw_mode_ = true;
        write_all("< ok >");
      }
      break;
    case Kind::kSend:
      if (!raw_mode_) refuse("send before rawmode");
      else {
        ++frames_received_;
        frames.push_back(m->frame);
      }
      break;
    case Kind::kHi:
    case Kind::kOk:
    case Kind::kFrame:
    case Kind::kError: refuse("a client sends open, rawmode or send, not this"); break;
  }
}

bool SocketcandServer::poll(double timeout_s, std::vector<fw::CanFrame>& frames) {
  if (!connected()) return false;
  pollfd p[2] = {{client_fd_, POLLIN, 0}, {listen_fd_, POLLIN, 0}};
  const timespec ts = to_timespec(timeout_s);
  if (::ppoll(p, 2, &ts, nullptr) < 0 && errno != EINTR) {
    drop_client();
    return false;
  }
  if (p[1].revents & POLLIN) {
    // One client at a time: a second one is told so and closed.
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd >= 0) {
      const char busy[] = "< error busy: another client is connected >";
      (void)!::send(fd, busy, sizeof busy - 1, MSG_NOSIGNAL);
      ::close(fd);
    }
  }
  if (!(p[0].revents & (POLLIN | POLLHUP | POLLERR))) return true;
  char buf[4096];
  bool gone = false;
  while (true) {
    const ssize_t n = ::recv(client_fd_, buf, sizeof buf, 0);
    if (n > 0) {
      std::string_view rest(buf, static_cast<std::size_t>(n));
      while (!rest.empty() && connected()) {
        const std::uint64_t oversized = framer_.oversized();
        rest.remove_prefix(framer_.feed(rest));
        if (framer_.oversized() != oversized)
          refuse("message longer than " + std::to_string(fw::SocketcandFramer::kMaxMessage) + " characters dropped");
        if (!framer_.message().empty()) {
          handle(framer_.message(), frames);
          framer_.clear_message();
        }
      }
      if (static_cast<std::size_t>(n) < sizeof buf) break;
    } else if (n == 0) {
      gone = true;
      break;
    } else if (errno == EINTR) {
      continue;
    } else {
      gone = errno != EAGAIN && errno != EWOULDBLOCK;
      break;
    }
  }
  if (gone) drop_client();
  return connected();
}

bool SocketcandServer::send_frame(const fw::CanFrame& frame, std::int64_t timestamp_us) {
  if (!connected()) return false;
  if (!raw_mode_) return true;
  ++frames_sent_;
  return write_all(fw::format_socketcand_frame(frame, timestamp_us));
}

}  // namespace springbok::sim
