// config/firmware.yaml and its strict loader: the committed file loads, typos and bad
// values are refused naming file, line and key, and the drives' ranges are checked
// against the leg (a torque range below Kt I_peak GR would saturate the replies).
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "springbok/firmware_app/firmware_config.hpp"
#include "springbok/fsm/executive_config.hpp"
#include "springbok/model/leg_config.hpp"

namespace springbok::firmware_app {
namespace {

std::string committed_text() {
  std::ifstream in(SPRINGBOK_CONFIG_DIR "/firmware.yaml");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int line_count(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(FirmwareConfig, CommittedFileLoadsAndFitsTheLeg) {
  const FirmwareConfig c = load_firmware_config(SPRINGBOK_CONFIG_DIR "/firmware.yaml");
  EXPECT_EQ(c.drives[0].joint, "hip");
  EXPECT_EQ(c.drives[0].id, 1u);
  EXPECT_EQ(c.drives[1].id, 2u);
  EXPECT_EQ(c.drives[0].ranges.torque_nm.max, 112.5);
  EXPECT_EQ(c.supervisor.drive_silent_s, 0.020);
  EXPECT_EQ(c.supervisor.over_voltage_v, 58.0);
  EXPECT_EQ(c.leg_config_path, SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");  // relative to the file
  const model::LegConfig leg = model::load_leg_config(c.leg_config_path);
  EXPECT_NO_THROW(check_against_leg(c, leg));
  // 50 A * 0.045 Nm/A * 50 = 112.5 Nm: the range is exactly the drive's peak.
  EXPECT_DOUBLE_EQ(leg.actuators[0].peak_current_a * leg.actuators[0].kt_nm_per_a * leg.actuators[0].gear_ratio, 112.5);
}

TEST(FirmwareConfig, AnUnknownKeyAppendedIsRefusedNamingFileLineAndKey) {
  const std::string text = committed_text() + "bogus_key: 1\n";
  try {
    parse_firmware_config(text, "firmware.yaml");
    FAIL();
  } catch (const model::ConfigError& e) {
    EXPECT_EQ(e.key_path(), "bogus_key");
    EXPECT_EQ(e.line(), line_count(text));
    EXPECT_NE(std::string(e.what()).find("firmware.yaml:" + std::to_string(line_count(text)) + ":1: bogus_key: unknown key"),
              std::string::npos)
        << e.what();
  }
}

TEST(FirmwareConfig, BadValuesAreRefusedNamingTheKey) {
  struct Case {
    const char* from;
    const char* to;
    const char* key;
  };
  const Case cases[] = {
      {"transport: socketcand", "transport: usb", "bus.transport"},
      {"drive_silent_s: 0.020", "drive_silent_ms: 20", "supervisor.drive_silent_s"},
      {"over_voltage_v: 58.0", "over_voltage_v: 70.0", "supervisor.over_voltage_v"},  // the reply byte saturates at 63.75 V
      {"    id: 2", "    id: 1", "drives.knee.id"},
      {"      kp_nm_per_rad: [0.0, 3000.0]\n      kd_nm_s_per_rad: [0.0, 25.0]\n      torque_nm: [-112.5, 112.5]\n      bus_voltage_v: [0.0, 63.75]\n\nleg",
       "      kp_nm_per_rad: [3000.0, 0.0]\n      kd_nm_s_per_rad: [0.0, 25.0]\n      torque_nm: [-112.5, 112.5]\n      bus_voltage_v: [0.0, 63.75]\n\nleg",
       "drives.knee.ranges.kp_nm_per_rad"},
      {"damping_kd_nm_s_per_rad: 3.0", "damping_kd_nm_s_per_rad: 30.0", "supervisor.damping_kd_nm_s_per_rad"},  // above the drives' Kd range
      {"rate_hz: 1000.0", "rate_hz: nan", "loop.rate_hz"},
  };
  for (const Case& c : cases) {
    std::string text = committed_text();
    const auto at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    text.replace(at, std::string(c.from).size(), c.to);
    try {
      parse_firmware_config(text, "firmware.yaml");
      ADD_FAILURE() << "accepted: " << c.to;
    } catch (const model::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.key), std::string::npos) << c.to << " -> " << e.what();
      EXPECT_GT(e.line(), 0) << e.what();
    }
  }
}

TEST(FirmwareConfig, ATorqueRangeBelowTheDrivesPeakIsRefused) {
  FirmwareConfig c = load_firmware_config(SPRINGBOK_CONFIG_DIR "/firmware.yaml");
  c.drives[1].ranges.torque_nm = {-18, 18};  // the AK80-6 default: this leg's drive reaches 112.5 Nm
  const model::LegConfig leg = model::load_leg_config(c.leg_config_path);
  try {
    check_against_leg(c, leg);
    FAIL();
  } catch (const model::ConfigError& e) {
    EXPECT_EQ(e.key_path(), "drives.knee.ranges.torque_nm");
    EXPECT_NE(std::string(e.what()).find("+-112.5 Nm"), std::string::npos) << e.what();
  }
}

// The ranges are the drive's MIT encoding: position, velocity and torque decoded
// symmetrically about zero, the gains and the bus voltage from zero, each below a
// ceiling far above any drive of this class. A one-sided torque range made a 0 Nm
// command decode as -112.5 Nm, +-1e308 as NaN; both, +-11250 and a negative Kd minimum
// (which used to be reported as the Kp key) are refused at file:line naming the key.
TEST(FirmwareConfig, RangesThatAreNotTheDrivesEncodingAreRefusedNamingTheKey) {
  struct Case {
    const char* from;
    const char* to;
    const char* message;
  };
  const Case cases[] = {
      {"torque_nm: [-112.5, 112.5]", "torque_nm: [-112.5, 1e308]",
       "drives.hip.ranges.torque_nm: expected [-max, max] with max <= 1000 Nm (the drive's MIT encoding: a signed field "
       "decoded symmetrically about zero), got [-112.5, 1e+308]"},
      {"torque_nm: [-112.5, 112.5]", "torque_nm: [-1e308, 1e308]", "drives.hip.ranges.torque_nm: expected [-max, max]"},
      {"torque_nm: [-112.5, 112.5]", "torque_nm: [-11250, 11250]", "got [-11250, 11250]"},
      {"position_rad: [-12.5, 12.5]", "position_rad: [-12.5, 20.0]", "drives.hip.ranges.position_rad: expected [-max, max]"},
      {"velocity_rad_per_s: [-65.0, 65.0]", "velocity_rad_per_s: [-1e308, 1e308]",
       "drives.hip.ranges.velocity_rad_per_s: expected [-max, max] with max <= 500 rad/s"},
      {"kp_nm_per_rad: [0.0, 3000.0]", "kp_nm_per_rad: [0.0, 1e308]", "drives.hip.ranges.kp_nm_per_rad: expected [0, max]"},
      {"kd_nm_s_per_rad: [0.0, 25.0]", "kd_nm_s_per_rad: [-1, 25]", "drives.hip.ranges.kd_nm_s_per_rad: expected [0, max]"},
      {"bus_voltage_v: [0.0, 63.75]", "bus_voltage_v: [0.0, 1e308]", "drives.hip.ranges.bus_voltage_v: expected [0, max]"},
      {"velocity_limit_rad_per_s: 30.0", "velocity_limit_rad_per_s: 1e308", "supervisor.velocity_limit_rad_per_s: expected"},
      {"position_margin_rad: 0.2", "position_margin_rad: 1e308", "supervisor.position_margin_rad: expected"},
      {"rest_velocity_rad_per_s: 0.05", "rest_velocity_rad_per_s: 1e308", "supervisor.rest_velocity_rad_per_s: expected"},
  };
  for (const Case& c : cases) {
    std::string text = committed_text();
    const auto at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    text.replace(at, std::string(c.from).size(), c.to);
    try {
      parse_firmware_config(text, "firmware.yaml");
      ADD_FAILURE() << "accepted: " << c.to;
    } catch (const model::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << c.to << " -> " << e.what();
      EXPECT_GT(e.line(), 0) << e.what();
    }
  }
}

TEST(FirmwareConfig, ATorqueRangeBeyondTwiceTheDrivesPeakIsRefused) {
  FirmwareConfig c = load_firmware_config(SPRINGBOK_CONFIG_DIR "/firmware.yaml");
  c.drives[0].ranges.torque_nm = {-300, 300};  // symmetric and below the ceiling, but not this leg's 112.5 Nm drive
  const model::LegConfig leg = model::load_leg_config(c.leg_config_path);
  try {
    check_against_leg(c, leg);
    FAIL();
  } catch (const model::ConfigError& e) {
    EXPECT_EQ(e.key_path(), "drives.hip.ranges.torque_nm");
    EXPECT_NE(std::string(e.what()).find("within +-225 Nm, got [-300, 300]"), std::string::npos) << e.what();
  }
}

// A reply names its drive in its first byte (protocols.md): hip id 258 would be read as
// the knee's 2. Ids above 255 are refused naming the key and the id they would alias,
// with one message for all of them (2048 and up, past the 11-bit CAN range, used to get
// the reader's generic range message instead); 0 and below name the 1 to 255 range too.
TEST(FirmwareConfig, DriveIdsBeyondTheReplysIdByteAreRefused) {
  const std::string committed = committed_text();
  const auto hip_id = committed.find("    id: 1\n");
  ASSERT_NE(hip_id, std::string::npos);
  // The message for hip id `id`, which must be refused naming drives.hip.id.
  auto refusal = [&](const std::string& id) -> std::string {
    std::string text = committed;
    text.replace(hip_id, 10, "    id: " + id + "\n");
    try {
      parse_firmware_config(text, "firmware.yaml");
    } catch (const model::ConfigError& e) {
      EXPECT_EQ(e.key_path(), "drives.hip.id") << e.what();
      return e.what();
    }
    ADD_FAILURE() << "accepted hip id " << id;
    return "";
  };
  for (const std::string id : {"258", "256", "2047", "2048", "100000"}) {
    const std::string m = refusal(id);
    EXPECT_NE(m.find("expected a drive id of 1 to 255"), std::string::npos) << m;
    EXPECT_NE(m.find("read as id " + std::to_string(std::stoi(id) & 0xFF)), std::string::npos) << m;
  }
  for (const std::string id : {"0", "-3"}) {
    const std::string m = refusal(id);
    EXPECT_NE(m.find("expected a drive id of 1 to 255, got " + id), std::string::npos) << m;
  }
  // 255 is the largest the byte carries: accepted.
  std::string text = committed;
  text.replace(hip_id, 10, "    id: 255\n");
  EXPECT_EQ(parse_firmware_config(text, "firmware.yaml").drives[0].id, 255u);
}

// The bus sits at the pack's 51.2 V: an over-voltage threshold of 10 V passed the dry
// run and latched the real run at tick 1. At or below the pack's nominal: refused.
TEST(FirmwareConfig, AnOverVoltageThresholdAtOrBelowThePacksVoltageIsRefused) {
  FirmwareConfig c = load_firmware_config(SPRINGBOK_CONFIG_DIR "/firmware.yaml");
  const model::LegConfig leg = model::load_leg_config(c.leg_config_path);
  ASSERT_EQ(leg.battery.nominal_voltage_v, 51.2);
  for (const double v : {10.0, 51.2}) {
    c.supervisor.over_voltage_v = v;
    try {
      check_against_leg(c, leg);
      ADD_FAILURE() << "accepted over_voltage_v " << v;
    } catch (const model::ConfigError& e) {
      EXPECT_EQ(e.key_path(), "supervisor.over_voltage_v");
      EXPECT_NE(std::string(e.what()).find("above the pack's nominal 51.2 V (battery.nominal_voltage_v"), std::string::npos) << e.what();
    }
  }
  c.supervisor.over_voltage_v = 51.25;  // one reply count (0.25 V) above: accepted
  EXPECT_NO_THROW(check_against_leg(c, leg));
}

// The executive's tick_s and the loop's rate describe one period: 0.002 s against
// 1000 Hz passed. And the executive's bus range must hold the pack's voltage.
TEST(FirmwareConfig, TheExecutivesTickAndBusRangeMustFitTheLoopAndThePack) {
  const FirmwareConfig c = load_firmware_config(SPRINGBOK_CONFIG_DIR "/firmware.yaml");
  const model::LegConfig leg = model::load_leg_config(c.leg_config_path);
  const fsm::ExecutiveConfig exec = fsm::load_executive_config(c.executive_config_path);
  const auto& range = exec.safety.bus_voltage_range_v;
  EXPECT_NO_THROW(check_against_executive(c, exec.tick_s, range[0], range[1], "executive.yaml", leg));
  try {
    check_against_executive(c, 0.002, range[0], range[1], "executive.yaml", leg);
    ADD_FAILURE() << "accepted tick_s 0.002 at 1000 Hz";
  } catch (const model::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.key_path(), "loop.rate_hz");
    EXPECT_NE(m.find("tick_s (executive.yaml) to be 1 / loop.rate_hz ("), std::string::npos) << m;
    EXPECT_NE(m.find("tick_s 0.002 s, rate_hz 1000 Hz"), std::string::npos) << m;
  }
  for (const auto& [lo, hi] : {std::pair{52.0, 60.0}, std::pair{40.0, 51.2}}) {
    try {
      check_against_executive(c, exec.tick_s, lo, hi, "executive.yaml", leg);
      ADD_FAILURE() << "accepted the bus range [" << lo << ", " << hi << "]";
    } catch (const model::ConfigError& e) {
      EXPECT_EQ(e.key_path(), "safety.bus_voltage_range_v");
      EXPECT_NE(std::string(e.what()).find("executive.yaml"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("nominal 51.2 V"), std::string::npos) << e.what();
    }
  }
}

// The thrust plays at Kp 3000 / Kd 20: with the protocol's default 0..500 / 0..5 ranges
// the wire would clamp it silently (a stiffness 6x lower than planned), so start-up
// refuses drive ranges below what the executive may command.
TEST(FirmwareConfig, DriveGainRangesMustCarryTheExecutivesGains) {
  FirmwareConfig c = load_firmware_config(SPRINGBOK_CONFIG_DIR "/firmware.yaml");
  const fsm::ExecutiveConfig exec = fsm::load_executive_config(c.executive_config_path);
  EXPECT_NO_THROW(check_gains_fit_drives(c, exec.safety.max_kp_nm_per_rad, exec.safety.max_kd_nm_s_per_rad, "executive.yaml"));
  const std::pair<const char*, ValueRange DriveRanges::*> gains[] = {{"kp_nm_per_rad", &DriveRanges::kp_nm_per_rad},
                                                                     {"kd_nm_s_per_rad", &DriveRanges::kd_nm_s_per_rad}};
  for (const auto& [key, member] : gains) {
    FirmwareConfig narrow = c;
    narrow.drives[0].ranges.*member = key[1] == 'p' ? ValueRange{0, 500} : ValueRange{0, 5};  // protocol defaults
    try {
      check_gains_fit_drives(narrow, exec.safety.max_kp_nm_per_rad, exec.safety.max_kd_nm_s_per_rad, "executive.yaml");
      ADD_FAILURE() << key;
    } catch (const model::ConfigError& e) {
      EXPECT_EQ(e.key_path(), std::string("drives.hip.ranges.") + key);
      EXPECT_NE(std::string(e.what()).find(std::string("safety.max_") + key), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace springbok::firmware_app
