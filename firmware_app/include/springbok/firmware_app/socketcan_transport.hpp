#pragma once
// SocketCAN raw sockets (PF_CAN/CAN_RAW) and interface set-up through libsocketcan.
// On a kernel without AF_CAN (the development machines: errno 97) `open` throws
// TransportError saying so; nothing else here needs the kernel to build.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "springbok/firmware_app/socketcand.hpp"  // TransportError
#include "springbok/firmware_app/transport.hpp"

namespace springbok::firmware_app {

/// The controller state as libsocketcan reports it (CAN_STATE_*).
enum class CanState { kErrorActive, kErrorWarning, kErrorPassive, kBusOff, kStopped, kSleeping, kUnknown };
const char* to_string(CanState s);

/// Interface set-up through libsocketcan (netlink; needs CAP_NET_ADMIN for the setters).
/// Each throws TransportError naming the interface and the call on failure.
struct CanInterface {
  std::string name;
  void set_bitrate(std::uint32_t bitrate_bps) const;  ///< the interface must be stopped
  void start() const;
  void stop() const;
  void restart() const;  ///< after bus-off (when the driver's auto-restart is off)
  CanState state() const;
};

struct SocketCanOptions {
  std::string interface = "can0";
  /// Receive filter: only these ids reach the socket (the drives' replies); errors by
  /// the error mask (bus-off, controller, no-ACK, TX timeout, restarted, ...).
  std::vector<std::uint32_t> receive_ids;
  std::uint32_t error_mask = bus_error::kTxTimeout | bus_error::kController | bus_error::kNoAck | bus_error::kBusOff |
                             bus_error::kBusError | bus_error::kRestarted | bus_error::kTransceiver | bus_error::kProtocol;
};

class SocketCanTransport final : public Transport {
 public:
  /// Opens a non-blocking raw socket bound to the interface, with filters, error
  /// frames and SO_TIMESTAMP; throws TransportError (naming AF_CAN's absence when the
  /// kernel has none).
  static std::unique_ptr<SocketCanTransport> open(const SocketCanOptions& options);
  ~SocketCanTransport() override;

  bool send(const CanFrame& frame) override;
  std::size_t receive(std::span<RxFrame> out) override;
  bool wait_readable(std::int64_t timeout_us) override;
  const TransportCounters& counters() const override { return counters_; }
  const std::string& interface_name() const override { return options_.interface; }
  std::string describe() const override { return "socketcan " + options_.interface; }
  /// Kernel receive timestamp of the last frame received (SO_TIMESTAMP), microseconds.
  std::int64_t last_timestamp_us() const { return last_timestamp_us_; }

 private:
  SocketCanTransport(int fd, SocketCanOptions o) : fd_(fd), options_(std::move(o)) {}
  int fd_;
  SocketCanOptions options_;
  TransportCounters counters_;
  std::int64_t last_timestamp_us_ = 0;
};

/// Whether this kernel offers AF_CAN at all (tests skip with this reason otherwise).
bool af_can_available(std::string* why = nullptr);

}  // namespace springbok::firmware_app
