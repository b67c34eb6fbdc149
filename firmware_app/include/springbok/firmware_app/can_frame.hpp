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

struct CandumpLine {
  std::int64_t timestamp_us = 0;
  std::string interface;
  CanFrame frame;
};

/// Parses one candump log line; on failure returns nullopt and says why in `error`.
std::optional<CandumpLine> parse_candump_line(std::string_view line, std::string* error = nullptr);

}  // namespace springbok::firmware_app
