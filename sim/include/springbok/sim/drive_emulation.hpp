#pragma once
// The two drives as the bus sees them, frame by frame: the MIT "mini-cheetah" protocol
// (../shared/reference/protocols.md) spoken with the firmware's codec
// (springbok::firmware_app), so the simulated drives and the real firmware cannot
// disagree on the bit layout. What a drive does with a frame addressed to it:
//   - FF..FC enters motor mode (gains zero until the first command), FF..FD exits it
//     (limp), FF..FE makes the present position its zero;
//   - any other 8-byte frame is a command, decoded with the drive's ranges and applied
//     only in motor mode (ignored, but still answered, otherwise: as a real drive);
//   - every 8-byte frame is answered at once with a reply: position, velocity and the
//     torque field Kt i_q / eta (model::drive_reported_torque_nm), and the bus voltage
//     as a 7th byte when the drive's firmware reports it;
//   - frames of another length are not answered (counted as malformed);
//   - its watchdog zeroes Kp, Kd and the feed-forward torque when no command arrived for
//     more than watchdog_s (the joint goes limp, not damped).
// Time is the caller's (simulated) time; nothing here reads a clock.
#include <array>
#include <cstdint>
#include <optional>

#include "springbok/firmware_app/can_frame.hpp"
#include "springbok/firmware_app/mit_codec.hpp"
#include "springbok/model/leg_model.hpp"
#include "springbok/sim/controller.hpp"
#include "springbok/sim/sensors.hpp"

namespace springbok::sim {

struct EmulatedDriveSpec {
  std::uint8_t can_id = 1;                 ///< the id it listens on (and puts in byte 0 of its replies)
  firmware_app::DriveRanges ranges;        ///< its firmware's value ranges (the same as the host's config)
  std::uint32_t host_id = 0;               ///< the id of its replies
  double watchdog_s = 0.025;               ///< command timeout of the MIT firmware (~25 ms)
  bool report_bus_voltage = false;         ///< newer firmware: a 7-byte reply with the bus voltage
};

/// What the drive's own sensors say at the link, in the link's frame (before its zero offset).
struct DriveMeasurement {
  double position_rad = 0;
  double velocity_rad_per_s = 0;
  double torque_nm = 0;  ///< the reply's torque field: Kt i_q / eta
  double bus_voltage_v = 0;
};

struct DriveCounters {
  long commands = 0;                   ///< command frames applied (in motor mode)
  long ignored_not_in_motor_mode = 0;  ///< command frames received in rest mode
  long enter_motor_mode = 0, exit_motor_mode = 0, set_zero = 0;
  long malformed = 0;                  ///< frames with our id but not 8 bytes: not answered
  long replies = 0;
  long watchdog_trips = 0;             ///< times the watchdog zeroed the gains
};

class EmulatedDrive {
 public:
  explicit EmulatedDrive(const EmulatedDriveSpec& spec) : spec_(spec) {}

  const EmulatedDriveSpec& spec() const { return spec_; }
  /// Handles one frame with this drive's id at time now_s; returns the reply it sends
  /// (nullopt when it sends none).
  std::optional<firmware_app::CanFrame> receive(const firmware_app::CanFrame& frame, double now_s,
                                                const DriveMeasurement& m);
  /// The command its current loop tracks at now_s, at the link and in the link's frame
  /// (its zero offset added back): zero gains in rest mode or after the watchdog.
  DriveCommand command_at(double now_s);
  bool motor_mode() const { return motor_mode_; }
  double zero_offset_rad() const { return zero_offset_rad_; }
  const DriveCounters& counters() const { return counters_; }

 private:
  EmulatedDriveSpec spec_;
  bool motor_mode_ = false;
  bool watchdog_tripped_ = false;
  double last_command_s_ = 0;    ///< time of the last command (or of entering motor mode)
  double zero_offset_rad_ = 0;   ///< link position that the drive calls 0
  DriveCommand command_{};       ///< in the drive's frame, as decoded
  DriveCounters counters_{};
};

/// The leg's two drives on one bus: hip (joint 0) and knee (joint 1).
class DrivePair {
 public:
  /// `model` gives the reply's torque field (model::drive_reported_torque_nm); kept by reference.
  DrivePair(const model::Model& model, const std::array<EmulatedDriveSpec, 2>& specs);

  /// The joint (0 hip, 1 knee) of the drive listening on `can_id`, or -1.
  int joint_of(std::uint32_t can_id) const;
  /// A frame from the host at now_s, with the sensor readings of the latest tick:
  /// the addressed drive handles it and its reply comes back (nullopt: not for a drive,
  /// or not answered).
  std::optional<firmware_app::CanFrame> receive(const firmware_app::CanFrame& frame, double now_s,
                                                const SensorReadings& readings);
  /// Both drives' commands in force at now_s (at the link).
  JointCommands commands_at(double now_s);
  EmulatedDrive& drive(int joint) { return drives_[static_cast<std::size_t>(joint)]; }
  const EmulatedDrive& drive(int joint) const { return drives_[static_cast<std::size_t>(joint)]; }

 private:
  const model::Model& model_;
  std::array<EmulatedDrive, 2> drives_;
};

}  // namespace springbok::sim
