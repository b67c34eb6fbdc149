#pragma once
// A socketcand server (CAN over TCP, ../shared/reference/protocols.md) for one client
// on the loopback interface: the bus that `leg_sim serve` puts its simulated drives on,
// because this machine has no AF_CAN and no vcan.
//   server `< hi >`; client `< open BUS >` -> `< ok >`; client `< rawmode >` -> `< ok >`;
//   then client `< send ID DLC B0 .. >` (hex id, decimal dlc, hex bytes) and the server
//   pushes `< frame ID SEC.USEC B0B1.. >`. Anything malformed is answered with
//   `< error WHY >` and otherwise ignored: no input can crash or stall the server.
// The messages are framed, parsed and formatted by the firmware's socketcand codec
// (springbok/firmware_app/socketcand.hpp), so client and server share one grammar; this
// class adds the sockets and the server's side of the handshake.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "springbok/firmware_app/can_frame.hpp"
#include "springbok/firmware_app/socketcand.hpp"

namespace springbok::sim {

class SocketcandServer {
 public:
  /// Listens on 127.0.0.1:port (0: a free port the kernel picks; see port()) for a
  /// client that opens `bus_name`. Throws std::runtime_error naming the port if it cannot.
  SocketcandServer(std::string bus_name, std::uint16_t port);
  ~SocketcandServer();
  SocketcandServer(const SocketcandServer&) = delete;
  SocketcandServer& operator=(const SocketcandServer&) = delete;

  std::uint16_t port() const { return port_; }
  /// Waits up to timeout_s for a client (a second client is refused while one is
  /// connected); greets it with `< hi >`. Returns whether one is connected.
  bool accept_client(double timeout_s);
  /// Waits up to timeout_s for input from the client and handles all of it: answers
  /// open/rawmode/errors and appends the frames it sent in raw mode to `frames`.
  /// Returns false once the client has disconnected.
  bool poll(double timeout_s, std::vector<firmware_app::CanFrame>& frames);
  /// Pushes a frame to the client in raw mode (dropped before, as a real bus would not
  /// deliver it to a socket that has not opened it). Returns false if the client is gone.
  bool send_frame(const firmware_app::CanFrame& frame, std::int64_t timestamp_us);

  bool connected() const { return client_fd_ >= 0; }
  bool raw_mode() const { return raw_mode_; }
  long errors_sent() const { return errors_sent_; }
  long frames_received() const { return frames_received_; }
  long frames_sent() const { return frames_sent_; }

 private:
  bool write_all(std::string_view text);
  void drop_client();
  void handle(std::string_view message, std::vector<firmware_app::CanFrame>& frames);
  void refuse(const std::string& why);

  std::string bus_name_;
  int listen_fd_ = -1, client_fd_ = -1;
  std::uint16_t port_ = 0;
  bool open_ = false, raw_mode_ = false;
  firmware_app::SocketcandFramer framer_;
  long errors_sent_ = 0, frames_received_ = 0, frames_sent_ = 0;
};

}  // namespace springbok::sim
