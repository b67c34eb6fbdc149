#pragma once
// socketcand: CAN over TCP (../shared/reference/protocols.md). The message codec (both
// directions, so that sim/'s server can use it too), the byte-stream framer, and the
// client transport (`< hi >`, `< open BUS >`, `< rawmode >`, then `< send >` out and
// `< frame >` / `< error >` in).
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "springbok/firmware_app/transport.hpp"

namespace springbok::firmware_app {

struct SocketcandMessage {
  enum class Kind { kHi, kOk, kOpen, kRawMode, kSend, kFrame, kError };
  Kind kind = Kind::kHi;
  CanFrame frame;                 ///< kSend, kFrame
  bool is_error_frame = false;    ///< kFrame whose id carries CAN_ERR_FLAG
  std::uint32_t error_classes = 0;
  std::int64_t timestamp_us = 0;  ///< kFrame
  std::string text;               ///< kOpen: the bus; kError: the server's words
};

/// Parses one message, `< ... >` included (surrounding whitespace allowed). nullopt
/// with the reason in `error` for anything malformed: unknown verb, bad hex, an id
/// above 0x7FF (standard ids only) without the error flag, a dlc that disagrees with
/// the bytes, more than 8 bytes.
std::optional<SocketcandMessage> parse_socketcand_message(std::string_view message, std::string* error = nullptr);

/// `< send 1 8 0A 0B 0C 0D 0E 0F 10 11 >` into `out`; returns its length (< 64).
std::size_t format_socketcand_send(const CanFrame& frame, char (&out)[64]);
/// `< frame 1 1699999999.123456 0A0B0C >`, what a server pushes in raw mode.
std::string format_socketcand_frame(const CanFrame& frame, std::int64_t timestamp_us);

/// Splits a TCP byte stream into `< ... >` messages in a fixed buffer. A message longer
/// than kMaxMessage is dropped whole (counted) and the framer resynchronises at the
/// next '<'.
class SocketcandFramer {
 public:
  static constexpr std::size_t kMaxMessage = 128;
  /// Feeds bytes; returns how many were consumed (stops when a message is complete).
  std::size_t feed(std::string_view bytes);
  /// The completed message, valid until the next feed; empty if none.
  std::string_view message() const { return complete_ ? std::string_view(buf_.data(), len_) : std::string_view(); }
  void clear_message() {
    complete_ = false;
    len_ = 0;
  }
  std::uint64_t oversized() const { return oversized_; }

 private:
  std::array<char, kMaxMessage> buf_{};
  std::size_t len_ = 0;
  bool in_message_ = false, complete_ = false, skipping_ = false;
  std::uint64_t oversized_ = 0;
};

struct SocketcandOptions {
  std::string host = "127.0.0.1";
  int port = 29536;
  std::string bus = "can0";
  double connect_timeout_s = 10.0;  ///< retries a refused connection until then (the server may still be starting)
  double reply_timeout_s = 2.0;     ///< for each handshake answer
};

/// The connection could not be made or the server refused the handshake.
class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SocketcandTransport final : public Transport {
 public:
  /// Connects and completes the handshake; throws TransportError naming the host, port
  /// and the step that failed.
  static std::unique_ptr<SocketcandTransport> connect(const SocketcandOptions& options);
  ~SocketcandTransport() override;

  bool send(const CanFrame& frame) override;
  std::size_t receive(std::span<RxFrame> out) override;
  bool wait_readable(std::int64_t timeout_us) override;
  const TransportCounters& counters() const override { return counters_; }
  const std::string& interface_name() const override { return options_.bus; }
  std::string describe() const override;

 private:
  SocketcandTransport(int fd, SocketcandOptions options) : fd_(fd), options_(std::move(options)) {}
  bool flush();
  bool lost(std::span<RxFrame> out, std::size_t& n);

  int fd_;
  SocketcandOptions options_;
  TransportCounters counters_;
  SocketcandFramer framer_;
  std::array<char, 65536> out_{};  ///< bytes not yet accepted by the kernel
  std::size_t out_len_ = 0;
  std::array<char, 4096> in_{};    ///< read but not yet framed
  std::size_t in_pos_ = 0, in_len_ = 0;
  bool lost_ = false, lost_reported_ = false;
  std::uint64_t counted_oversized_ = 0;
};

}  // namespace springbok::firmware_app
