#pragma once
// Tier-2 safety, independent of the executive (docs/firmware.md): it watches the bus,
// the drives' replies, the loop's deadlines and the executive's commands, and on any
// trip latches; the controller then commands damping (Kp 0, small Kd) to every drive
// itself. Pure logic: no clock, no I/O, no allocation; ticks are counted by the caller.
#include <array>
#include <cstdint>

#include "springbok/firmware_app/firmware_config.hpp"
#include "springbok/fsm/executive_io.hpp"

namespace springbok::firmware_app {

namespace trip {
inline constexpr std::uint32_t kDriveSilent = 1u << 0;
inline constexpr std::uint32_t kReplyOutOfRange = 1u << 1;
inline constexpr std::uint32_t kBusError = 1u << 2;   ///< an error frame (other than bus-off) or a lost transport
inline constexpr std::uint32_t kBusOff = 1u << 3;
inline constexpr std::uint32_t kOverVoltage = 1u << 4;
inline constexpr std::uint32_t kDeadlineStreak = 1u << 5;
inline constexpr std::uint32_t kNonFiniteCommand = 1u << 6;
}  // namespace trip
/// "drive-silent|bus-off" into `out`; returns out.
const char* describe_trips(std::uint32_t trips, char (&out)[160]);

struct JointLimits {
  double position_min_rad = 0, position_max_rad = 0;
};

class Supervisor {
 public:
  Supervisor(const SupervisorConfig& config, const std::array<JointLimits, 2>& limits, double period_s);

  /// A reply of joint j at tick `tick` (decoded); checks its values.
  void on_reply(int joint, double position_rad, double velocity_rad_per_s, std::uint64_t tick);
  /// An error frame's classes (bus_error bits).
  void on_bus_error(std::uint32_t classes, std::uint64_t tick);
  /// Once a tick before the executive steps: silence, bus voltage, deadline.
  void check_tick(std::uint64_t tick, bool deadline_missed, bool has_bus_voltage, double bus_voltage_v);
  /// Once a tick after the executive steps.
  void check_commands(const fsm::Outputs& out, std::uint64_t tick);

  bool latched() const { return trips_ != 0; }
  std::uint32_t trips() const { return trips_; }       ///< every cause seen since the latch
  std::uint32_t first_trip() const { return first_; }  ///< the one that latched
  std::uint64_t latch_tick() const { return latch_tick_; }
  int tripped_joint() const { return joint_; }         ///< -1 unless a drive-specific trip
  std::uint64_t silent_ticks_limit() const { return silent_ticks_; }

 private:
  void latch(std::uint32_t cause, std::uint64_t tick, int joint = -1);
  SupervisorConfig c_;
  std::array<JointLimits, 2> limits_;
  std::uint64_t silent_ticks_;
  std::array<std::uint64_t, 2> last_reply_tick_{};
  int miss_streak_ = 0;
  std::uint32_t trips_ = 0, first_ = 0;
  std::uint64_t latch_tick_ = 0;
  int joint_ = -1;
};

}  // namespace springbok::firmware_app
