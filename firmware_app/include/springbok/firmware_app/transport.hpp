#pragma once
// The bus as the loop sees it: non-blocking send and receive of classic CAN frames,
// plus the bus's error events, behind one interface with three implementations
// (SocketCAN raw sockets, a socketcand client over TCP, an in-process loopback).
// Neither send nor receive blocks or allocates once the transport is open.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "springbok/firmware_app/can_frame.hpp"

namespace springbok::firmware_app {

/// Error classes of a CAN error frame, the bit values of Linux's <linux/can/error.h>
/// (CAN_ERR_TX_TIMEOUT ...), so that SocketCAN error frames pass through unchanged.
namespace bus_error {
inline constexpr std::uint32_t kTxTimeout = 0x001;
inline constexpr std::uint32_t kLostArbitration = 0x002;
inline constexpr std::uint32_t kController = 0x004;  ///< controller problems (warning/passive levels)
inline constexpr std::uint32_t kProtocol = 0x008;
inline constexpr std::uint32_t kTransceiver = 0x010;
inline constexpr std::uint32_t kNoAck = 0x020;
inline constexpr std::uint32_t kBusOff = 0x040;
inline constexpr std::uint32_t kBusError = 0x080;
inline constexpr std::uint32_t kRestarted = 0x100;
/// Not a Linux class: the transport's peer reported an error (socketcand `< error >`)
/// or the connection to the bus was lost.
inline constexpr std::uint32_t kTransportLost = 0x10000000;
inline constexpr std::uint32_t kErrorFlag = 0x20000000;  ///< CAN_ERR_FLAG in a frame id
}  // namespace bus_error

/// One received item: a data frame, or an error event with its classes.
struct RxFrame {
  CanFrame frame;
  bool is_error = false;
  std::uint32_t error_classes = 0;  ///< bus_error bits when is_error
};

/// Counted by every transport; read by the loop for the run report.
struct TransportCounters {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t error_events = 0;
  std::uint64_t tx_enobufs = 0;     ///< SocketCAN TX queue full (the 10-frame default)
  std::uint64_t tx_eagain = 0;      ///< socket buffer full
  std::uint64_t tx_failed = 0;      ///< any other send failure
  std::uint64_t rx_malformed = 0;   ///< unparsable frames/messages, dropped
  std::uint64_t rx_overflow = 0;    ///< frames dropped because a fixed buffer was full
};

class Transport {
 public:
  virtual ~Transport() = default;
  /// Queues one frame without blocking; false (and counted) if it could not be.
  virtual bool send(const CanFrame& frame) = 0;
  /// Moves up to out.size() already-received items into `out` without blocking.
  virtual std::size_t receive(std::span<RxFrame> out) = 0;
  /// Waits up to `timeout_us` for something to receive (start-up only, never the loop).
  virtual bool wait_readable(std::int64_t timeout_us) = 0;
  virtual const TransportCounters& counters() const = 0;
  /// The CAN interface name logged in the candump file (e.g. "can0").
  virtual const std::string& interface_name() const = 0;
  /// One line for the start-up report, e.g. "socketcand 127.0.0.1:29536 can0".
  virtual std::string describe() const = 0;
};

}  // namespace springbok::firmware_app
