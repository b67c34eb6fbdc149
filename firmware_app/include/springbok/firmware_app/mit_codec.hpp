#pragma once
// The MIT "mini-cheetah" drive protocol (see ../shared/reference/protocols.md): command
// and reply packing with per-drive value ranges, and the special mode frames.
// Encoding: uint = (x - min) * (2^bits - 1) / (max - min), truncated; the encoder
// clamps to the range first (the wire format cannot say "out of range").
#include <cstdint>
#include <optional>
#include <string>

#include "springbok/firmware_app/can_frame.hpp"

namespace springbok::firmware_app {

struct ValueRange {
  double min = 0, max = 0;
};

/// A drive model's ranges (its firmware's constants; configured per drive).
struct DriveRanges {
  ValueRange position_rad{-12.5, 12.5};
  ValueRange velocity_rad_per_s{-65.0, 65.0};
  ValueRange kp_nm_per_rad{0.0, 500.0};
  ValueRange kd_nm_s_per_rad{0.0, 5.0};
  ValueRange torque_nm{-18.0, 18.0};
  /// The optional 7th reply byte of newer firmware: the bus voltage, 8 bits over this
  /// range (0.25 V a count by default, enough to see a 58 V over-voltage on a 48 V bus).
  ValueRange bus_voltage_v{0.0, 63.75};
};

/// One joint's command: the drive computes tau = kp (p - q) + kd (v - qdot) + tau_ff.
struct DriveCommand {
  double position_rad = 0, velocity_rad_per_s = 0, kp_nm_per_rad = 0, kd_nm_s_per_rad = 0, torque_ff_nm = 0;
};

struct DriveReply {
  std::uint8_t drive_id = 0;
  double position_rad = 0, velocity_rad_per_s = 0, torque_nm = 0;
  bool has_bus_voltage = false;  ///< a 7-byte reply (encode_reply writes 7 bytes when set)
  double bus_voltage_v = 0;
};

enum class SpecialCommand : std::uint8_t { kEnterMotorMode = 0xFC, kExitMotorMode = 0xFD, kSetZero = 0xFE };

/// Quantises x in `r` to `bits` bits, clamping first.
std::uint32_t encode_value(double x, const ValueRange& r, int bits);
double decode_value(std::uint32_t u, const ValueRange& r, int bits);

CanFrame encode_command(std::uint32_t drive_id, const DriveCommand& c, const DriveRanges& r);
/// The inverse of encode_command on the wire values (quantised).
DriveCommand decode_command(const CanFrame& f, const DriveRanges& r);
CanFrame encode_reply(std::uint8_t drive_id, const DriveReply& reply, const DriveRanges& r, std::uint32_t host_id = 0);
/// nullopt with the reason in `error` for a frame that is not a reply (wrong length).
std::optional<DriveReply> decode_reply(const CanFrame& f, const DriveRanges& r, std::string* error = nullptr);
CanFrame special_frame(std::uint32_t drive_id, SpecialCommand c);
/// The special command a frame carries, if it is one.
std::optional<SpecialCommand> as_special(const CanFrame& f);

}  // namespace springbok::firmware_app
