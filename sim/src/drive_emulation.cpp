#include "springbok/sim/drive_emulation.hpp"

#include <stdexcept>
#include <string>

#include "springbok/model/actuator.hpp"

namespace springbok::sim {

namespace fw = springbok::firmware_app;

std::optional<fw::CanFrame> EmulatedDrive::receive(const fw::CanFrame& frame, double now_s, const DriveMeasurement& m) {
  if (frame.dlc != 8) {
    ++counters_.malformed;
    return std::nullopt;
  }
  if (const auto special = fw::as_special(frame)) {
    switch (*special) {
      case fw::SpecialCommand::kEnterMotorMode:
        ++counters_.enter_motor_mode;
        if (!motor_mode_) {
          // A drive enters motor mode with zero gains; the watchdog runs from here.
          motor_mode_ = true;
          command_ = DriveCommand{};
          last_command_s_ = now_s;
          watchdog_tripped_ = false;
        }
        break;
      case fw::SpecialCommand::kExitMotorMode:
        ++counters_.exit_motor_mode;
        motor_mode_ = false;
        command_ = DriveCommand{};
        break;
      case fw::SpecialCommand::kSetZero:
        ++counters_.set_zero;
        zero_offset_rad_ = m.position_rad;
        break;
    }
  } else if (motor_mode_) {
    const fw::DriveCommand c = fw::decode_command(frame, spec_.ranges);
    command_ = DriveCommand{c.position_rad, c.velocity_rad_per_s, c.kp_nm_per_rad, c.kd_nm_s_per_rad, c.torque_ff_nm};
    last_command_s_ = now_s;
    watchdog_tripped_ = false;
    ++counters_.commands;
  } else {
    ++counters_.ignored_not_in_motor_mode;
  }
  ++counters_.replies;
  fw::DriveReply reply{spec_.can_id, m.position_rad - zero_offset_rad_, m.velocity_rad_per_s, m.torque_nm};
  reply.has_bus_voltage = spec_.report_bus_voltage;
  reply.bus_voltage_v = m.bus_voltage_v;
  return fw::encode_reply(spec_.can_id, reply, spec_.ranges, spec_.host_id);
}

DriveCommand EmulatedDrive::command_at(double now_s) {
  if (!motor_mode_) return DriveCommand{};
  if (now_s - last_command_s_ > spec_.watchdog_s) {
    if (!watchdog_tripped_) ++counters_.watchdog_trips;
    watchdog_tripped_ = true;
  }
  DriveCommand c = command_;
  c.position_rad += zero_offset_rad_;
  if (watchdog_tripped_) c.kp_nm_per_rad = c.kd_nm_s_per_rad = c.torque_ff_nm = 0;
  return c;
}

DrivePair::DrivePair(const model::Model& model, const std::array<EmulatedDriveSpec, 2>& specs)
    : model_(model), drives_{EmulatedDrive(specs[0]), EmulatedDrive(specs[1])} {
  if (specs[0].can_id == specs[1].can_id)
    throw std::invalid_argument("the two drives need different CAN ids, both are " + std::to_string(specs[0].can_id));
  for (const auto& s : specs)
    if (s.can_id == s.host_id)
      throw std::invalid_argument("drive CAN id " + std::to_string(s.can_id) + " equals the host id of its replies");
}

int DrivePair::joint_of(std::uint32_t can_id) const {
  for (int j = 0; j < 2; ++j)
    if (drives_[static_cast<std::size_t>(j)].spec().can_id == can_id) return j;
  return -1;
}

std::optional<fw::CanFrame> DrivePair::receive(const fw::CanFrame& frame, double now_s, const SensorReadings& r) {
  const int j = joint_of(frame.id);
  if (j < 0) return std::nullopt;
  const auto js = static_cast<std::size_t>(j);
  const DriveMeasurement m{r.position_rad[js], r.velocity_rad_per_s[js],
                           model::drive_reported_torque_nm(model_, j, r.current_a[js]), r.bus_voltage_v};
  return drives_[js].receive(frame, now_s, m);
}

JointCommands DrivePair::commands_at(double now_s) { return {drives_[0].command_at(now_s), drives_[1].command_at(now_s)}; }

}  // namespace springbok::sim
