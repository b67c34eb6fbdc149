#include "springbok/firmware_app/supervisor.hpp"

#include <cmath>
#include <cstring>

#include "springbok/firmware_app/transport.hpp"

namespace springbok::firmware_app {

const char* describe_trips(std::uint32_t trips, char (&out)[160]) {
  static const char* names[] = {"drive-silent", "reply-out-of-range", "bus-error", "bus-off", "over-voltage", "deadline-streak", "non-finite-command"};
  out[0] = '\0';
  for (int i = 0; i < 7; ++i)
    if (trips & (1u << i)) {
      if (out[0]) std::strncat(out, "|", sizeof out - std::strlen(out) - 1);
      std::strncat(out, names[i], sizeof out - std::strlen(out) - 1);
    }
  if (!out[0]) std::strncat(out, "none", sizeof out - 1);
  return out;
}

Supervisor::Supervisor(const SupervisorConfig& config, const std::array<JointLimits, 2>& limits, double period_s)
    : c_(config), limits_(limits), silent_ticks_(static_cast<std::uint64_t>(std::llround(config.drive_silent_s / period_s))) {
  if (silent_ticks_ < 1) silent_ticks_ = 1;
}

void Supervisor::latch(std::uint32_t cause, std::uint64_t tick, int joint) {
  if (trips_ == 0) {
    first_ = cause;
    latch_tick_ = tick;
    joint_ = joint;
  }
  trips_ |= cause;
}

void Supervisor::on_reply(int joint, double q, double v, std::uint64_t tick) {
  last_reply_tick_[joint] = tick;
  const JointLimits& l = limits_[joint];
  if (!(q >= l.position_min_rad - c_.position_margin_rad && q <= l.position_max_rad + c_.position_margin_rad) ||
      !(std::fabs(v) <= c_.velocity_limit_rad_per_s))
    latch(trip::kReplyOutOfRange, tick, joint);
}

void Supervisor::on_bus_error(std::uint32_t classes, std::uint64_t tick) {
  if (classes & bus_error::kBusOff)
    latch(trip::kBusOff, tick);
  else
    latch(trip::kBusError, tick);  // any error frame the socket was asked to deliver is one too many mid-jump
}

void Supervisor::check_tick(std::uint64_t tick, bool deadline_missed, bool has_bus_voltage, double bus_voltage_v) {
  for (int j = 0; j < 2; ++j)
    if (tick >= last_reply_tick_[j] + silent_ticks_) latch(trip::kDriveSilent, tick, j);
  if (has_bus_voltage && !(bus_voltage_v <= c_.over_voltage_v)) latch(trip::kOverVoltage, tick);
  miss_streak_ = deadline_missed ? miss_streak_ + 1 : 0;
  if (miss_streak_ >= c_.deadline_miss_streak) latch(trip::kDeadlineStreak, tick);
}

void Supervisor::check_commands(const fsm::Outputs& out, std::uint64_t tick) {
  for (const fsm::JointCommand& j : out.joints)
    if (!std::isfinite(j.position_rad) || !std::isfinite(j.velocity_rad_per_s) || !std::isfinite(j.kp_nm_per_rad) ||
        !std::isfinite(j.kd_nm_s_per_rad) || !std::isfinite(j.torque_ff_nm))
      latch(trip::kNonFiniteCommand, tick);
}

}  // namespace springbok::firmware_app
