// The simulated drives, frame by frame: modes, command decoding with the drive's ranges,
// replies (encoded with the firmware's codec, torque field Kt i_q / eta), the zero
// offset, the watchdog, and frames a drive does not answer.
#include <gtest/gtest.h>

#include <cmath>

#include "springbok/firmware_app/mit_codec.hpp"
#include "springbok/model/actuator.hpp"
#include "springbok/model/leg_config.hpp"
#include "springbok/sim/drive_emulation.hpp"

namespace {

namespace fw = springbok::firmware_app;
namespace sim = springbok::sim;
namespace model = springbok::model;

fw::DriveRanges leg_ranges() {
  fw::DriveRanges r;
  r.torque_nm = {-120.0, 120.0};  // above Kt I_peak GR = 112.5 Nm of the leg
  r.kp_nm_per_rad = {0.0, 5000.0};
  r.kd_nm_s_per_rad = {0.0, 50.0};
  return r;
}

sim::EmulatedDriveSpec spec(std::uint8_t id) {
  sim::EmulatedDriveSpec s;
  s.can_id = id;
  s.ranges = leg_ranges();
  return s;
}

// One wire count of a 16- and a 12-bit field: the resolution every decoded value has.
double lsb(const fw::ValueRange& r, int bits) { return (r.max - r.min) / ((1 << bits) - 1); }

const fw::DriveCommand kCommand{0.7, -1.5, 300.0, 10.0, 25.0};

TEST(DriveEmulation, RestModeAnswersButIgnoresCommands) {
  sim::EmulatedDrive d(spec(1));
  const auto reply = d.receive(fw::encode_command(1, kCommand, leg_ranges()), 0.0, {0.3, 0.0, 0.0, 0.0});
  ASSERT_TRUE(reply.has_value());
  EXPECT_EQ(reply->id, 0u);
  EXPECT_EQ(reply->dlc, 6);
  EXPECT_EQ(reply->data[0], 1);
  EXPECT_EQ(d.counters().ignored_not_in_motor_mode, 1);
  EXPECT_EQ(d.command_at(0.0), sim::DriveCommand{});
}

TEST(DriveEmulation, MotorModeStartsLimpThenTracksTheDecodedCommand) {
  sim::EmulatedDrive d(spec(1));
  ASSERT_TRUE(d.receive(fw::special_frame(1, fw::SpecialCommand::kEnterMotorMode), 0.0, {}));
  EXPECT_TRUE(d.motor_mode());
  EXPECT_EQ(d.command_at(0.0), sim::DriveCommand{});
  const fw::CanFrame f = fw::encode_command(1, kCommand, leg_ranges());
  ASSERT_TRUE(d.receive(f, 0.001, {}));
  // Exactly what the codec decodes (the drive sees the wire values, not the host's doubles).
  const fw::DriveCommand w = fw::decode_command(f, leg_ranges());
  const sim::DriveCommand c = d.command_at(0.001);
  EXPECT_EQ(c, (sim::DriveCommand{w.position_rad, w.velocity_rad_per_s, w.kp_nm_per_rad, w.kd_nm_s_per_rad, w.torque_ff_nm}));
  const fw::DriveRanges r = leg_ranges();
  EXPECT_NEAR(c.position_rad, kCommand.position_rad, lsb(r.position_rad, 16));
  EXPECT_NEAR(c.velocity_rad_per_s, kCommand.velocity_rad_per_s, lsb(r.velocity_rad_per_s, 12));
  EXPECT_NEAR(c.kp_nm_per_rad, kCommand.kp_nm_per_rad, lsb(r.kp_nm_per_rad, 12));
  EXPECT_NEAR(c.kd_nm_s_per_rad, kCommand.kd_nm_s_per_rad, lsb(r.kd_nm_s_per_rad, 12));
  EXPECT_NEAR(c.torque_ff_nm, kCommand.torque_ff_nm, lsb(r.torque_nm, 12));
  EXPECT_EQ(d.counters().commands, 1);
}

TEST(DriveEmulation, ReplyCarriesMeasurementTorqueFieldAndBusVoltage) {
  const model::Model m = model::Model::from_config(model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml"));
  sim::EmulatedDriveSpec hip = spec(1), knee = spec(2);
  knee.report_bus_voltage = true;
  sim::DrivePair pair(m, {hip, knee});
  sim::SensorReadings r;
  r.position_rad = {0.41, -1.23};
  r.velocity_rad_per_s = {3.5, -7.25};
  r.current_a = {12.0, -30.0};
  r.bus_voltage_v = 52.3;
  for (int j = 0; j < 2; ++j) {
    const auto id = static_cast<std::uint8_t>(j + 1);
    const auto reply = pair.receive(fw::special_frame(id, fw::SpecialCommand::kEnterMotorMode), 0.0, r);
    ASSERT_TRUE(reply.has_value());
    const auto decoded = fw::decode_reply(*reply, leg_ranges());
    ASSERT_TRUE(decoded.has_value());
    const fw::DriveRanges rg = leg_ranges();
    EXPECT_EQ(decoded->drive_id, id);
    // Truncating encoder: within one count below the true value.
    EXPECT_NEAR(decoded->position_rad, r.position_rad[j], lsb(rg.position_rad, 16));
    EXPECT_NEAR(decoded->velocity_rad_per_s, r.velocity_rad_per_s[j], lsb(rg.velocity_rad_per_s, 12));
    const double tau = model::drive_reported_torque_nm(m, j, r.current_a[j]);  // Kt i_q / eta
    EXPECT_NEAR(tau, r.current_a[j] * 0.045 * 50.0, 1e-12);
    EXPECT_NEAR(decoded->torque_nm, tau, lsb(rg.torque_nm, 12));
    EXPECT_EQ(reply->dlc, j == 0 ? 6 : 7);
    EXPECT_EQ(decoded->has_bus_voltage, j == 1);
    if (j == 1) {
      EXPECT_NEAR(decoded->bus_voltage_v, 52.3, lsb(rg.bus_voltage_v, 8));
    }
  }
  EXPECT_FALSE(pair.receive(fw::special_frame(3, fw::SpecialCommand::kEnterMotorMode), 0.0, r).has_value());
  EXPECT_EQ(pair.joint_of(2), 1);
  EXPECT_EQ(pair.joint_of(0), -1);
  EXPECT_THROW(sim::DrivePair(m, {spec(1), spec(1)}), std::invalid_argument);
}

TEST(DriveEmulation, WatchdogGoesLimpAfter25msWithoutACommand) {
  sim::EmulatedDrive d(spec(1));
  d.receive(fw::special_frame(1, fw::SpecialCommand::kEnterMotorMode), 0.0, {});
  d.receive(fw::encode_command(1, kCommand, leg_ranges()), 0.010, {});
  EXPECT_GT(d.command_at(0.030).kp_nm_per_rad, 0);  // 20 ms since the command
  const sim::DriveCommand limp = d.command_at(0.040);  // 30 ms since
  EXPECT_EQ(limp.kp_nm_per_rad, 0);
  EXPECT_EQ(limp.kd_nm_s_per_rad, 0);  // limp, not damped
  EXPECT_EQ(limp.torque_ff_nm, 0);
  EXPECT_TRUE(d.motor_mode());
  d.command_at(0.050);
  EXPECT_EQ(d.counters().watchdog_trips, 1);  // one trip, however long it lasts
  d.receive(fw::encode_command(1, kCommand, leg_ranges()), 0.060, {});
  EXPECT_GT(d.command_at(0.061).kp_nm_per_rad, 0);
  // A special frame is no command: it does not feed the watchdog.
  d.receive(fw::special_frame(1, fw::SpecialCommand::kEnterMotorMode), 0.080, {});
  EXPECT_EQ(d.command_at(0.090).kp_nm_per_rad, 0);
  EXPECT_EQ(d.counters().watchdog_trips, 2);
}

TEST(DriveEmulation, ExitMotorModeGoesLimpAndIgnoresLaterCommands) {
  sim::EmulatedDrive d(spec(1));
  d.receive(fw::special_frame(1, fw::SpecialCommand::kEnterMotorMode), 0.0, {});
  d.receive(fw::encode_command(1, kCommand, leg_ranges()), 0.001, {});
  ASSERT_TRUE(d.receive(fw::special_frame(1, fw::SpecialCommand::kExitMotorMode), 0.002, {}));
  EXPECT_FALSE(d.motor_mode());
  EXPECT_EQ(d.command_at(0.002), sim::DriveCommand{});
  ASSERT_TRUE(d.receive(fw::encode_command(1, kCommand, leg_ranges()), 0.003, {}));
  EXPECT_EQ(d.command_at(0.003), sim::DriveCommand{});
  EXPECT_EQ(d.counters().ignored_not_in_motor_mode, 1);
  EXPECT_EQ(d.counters().exit_motor_mode, 1);
}

TEST(DriveEmulation, SetZeroShiftsRepliesAndCommandsByThePresentPosition) {
  sim::EmulatedDrive d(spec(1));
  const double q0 = 1.25;  // the link position when zeroed
  d.receive(fw::special_frame(1, fw::SpecialCommand::kSetZero), 0.0, {q0, 0, 0, 0});
  EXPECT_EQ(d.zero_offset_rad(), q0);
  const auto reply = d.receive(fw::special_frame(1, fw::SpecialCommand::kEnterMotorMode), 0.0, {q0 + 0.5, 0, 0, 0});
  const auto decoded = fw::decode_reply(*reply, leg_ranges());
  EXPECT_NEAR(decoded->position_rad, 0.5, lsb(leg_ranges().position_rad, 16));
  const fw::CanFrame f = fw::encode_command(1, kCommand, leg_ranges());
  d.receive(f, 0.001, {});
  EXPECT_DOUBLE_EQ(d.command_at(0.001).position_rad, fw::decode_command(f, leg_ranges()).position_rad + q0);
}

TEST(DriveEmulation, FramesOfAnotherLengthAreNotAnswered) {
  sim::EmulatedDrive d(spec(1));
  fw::CanFrame f = fw::special_frame(1, fw::SpecialCommand::kEnterMotorMode);
  for (std::uint8_t dlc : {0, 1, 6, 7}) {
    f.dlc = dlc;
    EXPECT_FALSE(d.receive(f, 0.0, {}).has_value());
  }
  EXPECT_FALSE(d.motor_mode());
  EXPECT_EQ(d.counters().malformed, 4);
  EXPECT_EQ(d.counters().replies, 0);
}

}  // namespace
