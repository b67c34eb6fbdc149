#pragma once
// A classic CAN frame as every transport carries it, and its candump log form
// (`(seconds.micros) IFACE ID#DATA`, what can-utils' candump -l writes and canplayer
// reads).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace springbok::firmware_app {

struct CanFrame {
  std::uint32_t id = 0;  ///< 11-bit standard identifier
  std::uint8_t dlc = 0;  ///< 0..8
  std::array<std::uint8_t, 8> data{};
  bool operator==(const CanFrame&) const = default;
};

/// `(1699999999.123456) can0 123#DEADBEEF`; timestamp in microseconds.
std::string format_candump_line(std::int64_t timestamp_us, std::string_view interface, const CanFrame& frame);

/// An error frame as candump logs it: `(...) can0 20000040#0000000000000000`, the
/// error flag and classes (linux/can/error.h) in an 8-digit id, 8 data bytes.
std::string format_candump_error_line(std::int64_t timestamp_us, std::string_view interface, std::uint32_t error_classes);

struct CandumpLine {
  std::int64_t timestamp_us = 0;
  std::string interface;
  CanFrame frame;                  ///< its data for an error frame
  bool is_error = false;           ///< an 8-digit id with the error flag (0x20000000)
  std::uint32_t error_classes = 0;
};

/// Parses one candump log line; on failure returns nullopt and says why in `error`.
std::optional<CandumpLine> parse_candump_line(std::string_view line, std::string* error = nullptr);

}  // namespace springbok::firmware_app
