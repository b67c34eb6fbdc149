#pragma once
// A socketcand server for one client, on the loopback interface, in its own thread (the
// transport and firmware_app binary tests): it greets with `< hi >`, answers `< open >`
// with the configured answer (a refusal too) and `< rawmode >` with `< ok >`, hands each
// `< send >` frame to the test's handler (which may reply), and pushes any message the
// test queues.
#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "springbok/firmware_app/can_frame.hpp"

namespace springbok::testing {

class SocketcandServer {
 public:
  struct Options {
    int port = 0;                        ///< 0: any free port
    std::string open_answer = "< ok >";  ///< e.g. "< error no such bus can0 >"
    int listen_delay_ms = 0;             ///< > 0: bind and listen only this late (a late server)
  };
  /// `reply` sends one message (a formatted frame) to the client.
  using SendHandler = std::function<void(const firmware_app::CanFrame& frame, const std::function<void(const std::string&)>& reply)>;

  SocketcandServer(Options options, SendHandler on_send);
  ~SocketcandServer();
  SocketcandServer(const SocketcandServer&) = delete;
  SocketcandServer& operator=(const SocketcandServer&) = delete;

  /// The port it listens on (the given one; with 0 and no delay, the one it got).
  int port() const { return port_; }
  /// Sent to the client at the server's next poll (within ~5 ms).
  void push(const std::string& message);

 private:
  void bind_and_listen();
  void serve();
  Options options_;
  SendHandler on_send_;
  int listen_fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::mutex pushed_mutex_;
  std::vector<std::string> pushed_;
  std::thread thread_;
};

}  // namespace springbok::testing
