#include "springbok/firmware_app/mit_codec.hpp"

#include <algorithm>
#include <cmath>

namespace springbok::firmware_app {

std::uint32_t encode_value(double x, const ValueRange& r, int bits) {
  const double span = r.max - r.min;
  const double levels = static_cast<double>((1u << bits) - 1);
  if (!std::isfinite(x)) x = r.min + span / 2;  // defensive: never shift garbage onto the wire
  const double clamped = std::clamp(x, r.min, r.max);
  // Truncation as the protocol says, but a value within 1e-6 of a level counts as on it:
  // floating rounding must not turn a decoded wire value into the level below it.
  const double level = std::floor((clamped - r.min) * levels / span + 1e-6);
  return static_cast<std::uint32_t>(std::min(level, levels));
}

double decode_value(std::uint32_t u, const ValueRange& r, int bits) {
  const double levels = static_cast<double>((1u << bits) - 1);
  return r.min + static_cast<double>(u) * (r.max - r.min) / levels;
}

CanFrame encode_command(std::uint32_t drive_id, const DriveCommand& c, const DriveRanges& r) {
  const std::uint32_t p = encode_value(c.position_rad, r.position_rad, 16);
  const std::uint32_t v = encode_value(c.velocity_rad_per_s, r.velocity_rad_per_s, 12);
  const std::uint32_t kp = encode_value(c.kp_nm_per_rad, r.kp_nm_per_rad, 12);
  const std::uint32_t kd = encode_value(c.kd_nm_s_per_rad, r.kd_nm_s_per_rad, 12);
  const std::uint32_t t = encode_value(c.torque_ff_nm, r.torque_nm, 12);
  CanFrame f;
  f.id = drive_id;
  f.dlc = 8;
  f.data = {static_cast<std::uint8_t>(p >> 8), static_cast<std::uint8_t>(p & 0xFF), static_cast<std::uint8_t>(v >> 4),
            static_cast<std::uint8_t>(((v & 0xF) << 4) | (kp >> 8)), static_cast<std::uint8_t>(kp & 0xFF),
            static_cast<std::uint8_t>(kd >> 4), static_cast<std::uint8_t>(((kd & 0xF) << 4) | (t >> 8)),
            static_cast<std::uint8_t>(t & 0xFF)};
  // All-ones fields ending in FC..FE would read as a mode change on the drive: step
  // the position one count below its maximum instead (2.5e-4 of its range).
  if (as_special(f)) f.data[1] = 0xFE;
  return f;
}

DriveCommand decode_command(const CanFrame& f, const DriveRanges& r) {
  const auto& d = f.data;
  const std::uint32_t p = (d[0] << 8) | d[1];
  const std::uint32_t v = (d[2] << 4) | (d[3] >> 4);
  const std::uint32_t kp = ((d[3] & 0xF) << 8) | d[4];
  const std::uint32_t kd = (d[5] << 4) | (d[6] >> 4);
  const std::uint32_t t = ((d[6] & 0xF) << 8) | d[7];
  return {decode_value(p, r.position_rad, 16), decode_value(v, r.velocity_rad_per_s, 12),
          decode_value(kp, r.kp_nm_per_rad, 12), decode_value(kd, r.kd_nm_s_per_rad, 12), decode_value(t, r.torque_nm, 12)};
}

CanFrame encode_reply(std::uint8_t drive_id, const DriveReply& reply, const DriveRanges& r, std::uint32_t host_id) {
  const std::uint32_t p = encode_value(reply.position_rad, r.position_rad, 16);
  const std::uint32_t v = encode_value(reply.velocity_rad_per_s, r.velocity_rad_per_s, 12);
  const std::uint32_t t = encode_value(reply.torque_nm, r.torque_nm, 12);
  CanFrame f;
  f.id = host_id;
  f.dlc = 6;
  f.data = {drive_id, static_cast<std::uint8_t>(p >> 8), static_cast<std::uint8_t>(p & 0xFF),
            static_cast<std::uint8_t>(v >> 4), static_cast<std::uint8_t>(((v & 0xF) << 4) | (t >> 8)),
            static_cast<std::uint8_t>(t & 0xFF), 0, 0};
  if (reply.has_bus_voltage) {
    f.dlc = 7;
    f.data[6] = static_cast<std::uint8_t>(encode_value(reply.bus_voltage_v, r.bus_voltage_v, 8));
  }
  return f;
}

std::optional<DriveReply> decode_reply(const CanFrame& f, const DriveRanges& r, std::string* error) {
  // 6 bytes; newer firmware appends the bus voltage as a 7th.
  if (f.dlc != 6 && f.dlc != 7) {
    if (error) *error = "expected a 6- or 7-byte drive reply, got " + std::to_string(f.dlc) + " bytes";
    return std::nullopt;
  }
  const auto& d = f.data;
  const std::uint32_t p = (d[1] << 8) | d[2];
  const std::uint32_t v = (d[3] << 4) | (d[4] >> 4);
  const std::uint32_t t = ((d[4] & 0xF) << 8) | d[5];
  DriveReply out{d[0], decode_value(p, r.position_rad, 16), decode_value(v, r.velocity_rad_per_s, 12),
                 decode_value(t, r.torque_nm, 12)};
  if (f.dlc == 7) {
    out.has_bus_voltage = true;
    out.bus_voltage_v = decode_value(d[6], r.bus_voltage_v, 8);
  }
  return out;
}

CanFrame special_frame(std::uint32_t drive_id, SpecialCommand c) {
  CanFrame f;
  f.id = drive_id;
  f.dlc = 8;
  f.data = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, static_cast<std::uint8_t>(c)};
  return f;
}

std::optional<SpecialCommand> as_special(const CanFrame& f) {
  if (f.dlc != 8) return std::nullopt;
  for (int i = 0; i < 7; ++i)
    if (f.data[i] != 0xFF) return std::nullopt;
  if (f.data[7] >= 0xFC && f.data[7] <= 0xFE) return static_cast<SpecialCommand>(f.data[7]);
  return std::nullopt;
}

}  // namespace springbok::firmware_app
