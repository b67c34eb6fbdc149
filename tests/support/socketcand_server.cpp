#include "socketcand_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <string_view>

#include "springbok/firmware_app/socketcand.hpp"

namespace springbok::testing {

SocketcandServer::SocketcandServer(Options options, SendHandler on_send)
    : options_(std::move(options)), on_send_(std::move(on_send)), port_(options_.port) {
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
  const int one = 1;
  setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);  // a port a probe just released
  if (options_.listen_delay_ms == 0) bind_and_listen();  // port() known before the constructor returns
  thread_ = std::thread([this] {
    if (options_.listen_delay_ms > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(options_.listen_delay_ms));
      bind_and_listen();
    }
    serve();
  });
}

SocketcandServer::~SocketcandServer() {
  stop_ = true;
  thread_.join();
  ::close(listen_fd_);
}

void SocketcandServer::push(const std::string& message) {
  std::lock_guard<std::mutex> lock(pushed_mutex_);
  pushed_.push_back(message);
}

void SocketcandServer::bind_and_listen() {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(options_.port));
  ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
  ::listen(listen_fd_, 1);
  socklen_t len = sizeof a;
  getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
  if (options_.port == 0) port_ = ntohs(a.sin_port);
}

void SocketcandServer::serve() {
  pollfd p{listen_fd_, POLLIN, 0};
  while (!stop_ && poll(&p, 1, 20) <= 0) {
  }
  if (stop_) return;
  const int fd = ::accept(listen_fd_, nullptr, nullptr);
  // A reply per command, as socketcand sends them: with Nagle's algorithm the second of
  // a tick's two replies waited for the first's delayed ACK (~40 ms a lock-step tick).
  const int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  const auto put = [fd](const std::string& s) { ::send(fd, s.data(), s.size(), MSG_NOSIGNAL); };
  put("< hi >");
  firmware_app::SocketcandFramer framer;
  char buf[4096];
  enum class Stage { kOpen, kRawMode, kFrames } stage = Stage::kOpen;
  using Kind = firmware_app::SocketcandMessage::Kind;
  while (!stop_) {
    {
      std::lock_guard<std::mutex> lock(pushed_mutex_);
      for (const std::string& m : pushed_) put(m);
      pushed_.clear();
    }
    pollfd q{fd, POLLIN, 0};
    if (poll(&q, 1, 5) <= 0) continue;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    std::string_view rest(buf, static_cast<std::size_t>(n));
    while (!rest.empty()) {
      rest.remove_prefix(framer.feed(rest));
      if (framer.message().empty()) continue;
      const auto m = firmware_app::parse_socketcand_message(framer.message());
      framer.clear_message();
      if (!m) continue;
      if (stage == Stage::kOpen && m->kind == Kind::kOpen) {
        put(options_.open_answer);
        stage = Stage::kRawMode;
      } else if (stage == Stage::kRawMode && m->kind == Kind::kRawMode) {
        put("< ok >");
        stage = Stage::kFrames;
      } else if (stage == Stage::kFrames && m->kind == Kind::kSend) {
        on_send_(m->frame, put);
      }
    }
  }
  ::close(fd);
}

}  // namespace springbok::testing
