// config/executive.yaml: the shipped file loads; mistakes are refused naming the file,
// line and key and what was expected.
#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "springbok/fsm/executive_config.hpp"

namespace springbok::fsm {
namespace {

std::string shipped_text() {
  std::ifstream f(SPRINGBOK_CONFIG_DIR "/executive.yaml");
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string replaced(const std::string& text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at == std::string::npos) return text;
  return text.substr(0, at) + to + text.substr(at + from.size());
}

std::string error_of(const std::string& text) {
  try {
    parse_executive_config(text, "exec.yaml");
  } catch (const model::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ExecutiveConfig, ShippedFileLoads) {
  const ExecutiveConfig c = load_executive_config(SPRINGBOK_CONFIG_DIR "/executive.yaml");
  EXPECT_EQ(c.thrust.gains.kp_nm_per_rad[0], 3000.0);
  EXPECT_EQ(c.thrust.gains.kd_nm_s_per_rad[1], 20.0);
  EXPECT_EQ(c.estimation.contact.attach_n, 60.0);
  EXPECT_EQ(c.estimation.contact.release_n, 50.0);
  EXPECT_EQ(c.stance.mode, StanceMode::kOnRequest);
  EXPECT_EQ(c.thrust.feedforward, ThrustFeedforward::kPlanCurrent);
  EXPECT_EQ(c.safety.max_stale_ticks, 5);
}

TEST(ExecutiveConfig, UnknownKeyIsRefusedWithItsLine) {
  const std::string text = replaced(shipped_text(), "  dwell_s: 0.5", "  dwell_s: 0.5\n  dwel_time_s: 1.0");
  const std::string e = error_of(text);
  EXPECT_NE(e.find("exec.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("stance.dwel_time_s"), std::string::npos) << e;
  // The line of the typo: count lines up to it in the text.
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + text.find("dwel_time_s"), '\n'));
  EXPECT_NE(e.find(":" + std::to_string(line) + ":"), std::string::npos) << e;
}

TEST(ExecutiveConfig, BadValuesNameTheKeyAndWhatWasExpected) {
  struct Case {
    std::string from, to, key, expected;
  } cases[] = {
      {"mode: on_request", "mode: sometimes", "stance.mode", "on_request"},
      {"release_n: 50.0", "release_n: 70.0", "estimation.release_n", "below attach_n"},
      {"kp_nm_per_rad: [3000.0, 3000.0]", "kp_nm_per_rad: [3000.0]", "thrust.kp_nm_per_rad", "2"},
      {"kp_nm_per_rad: [3000.0, 3000.0]", "kp_nm_per_rad: [9000.0, 3000.0]", "thrust.kp_nm_per_rad", "max_kp"},
      {"max_stale_ticks: 5", "max_stale_ticks: -1", "safety.max_stale_ticks", ""},
      {"bus_voltage_range_v: [40.0, 60.0]", "bus_voltage_range_v: [60.0, 40.0]", "safety.bus_voltage_range_v", ""},
      {"max_duration_s: 1.5", "max_duration_s: 0.1", "braking.max_duration_s", "min_duration_s"},
      {"observer_gain_per_s: 1000.0", "observer_gain_per_s: .nan", "estimation.observer_gain_per_s", ""},
      {"\n  timeout_s: 1.0", "\n  timeout_s: 0.25", "foot_placement.timeout_s", "hop_blend_s + hold_s"},
      {"tolerance_m: 0.02", "tolerance_m: 0.0", "foot_placement.tolerance_m", ""},
      {"  hold_s: 0.2\n  timeout_s", "  hold_s: 0.0\n  timeout_s", "foot_placement.hold_s", ""},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    const std::string e = error_of(replaced(shipped_text(), c.from, c.to));
    EXPECT_NE(e.find("exec.yaml:"), std::string::npos) << e;
    EXPECT_NE(e.find(c.key), std::string::npos) << e;
    EXPECT_NE(e.find(c.expected), std::string::npos) << e;
  }
}

// Finite but absurd values (1e308 passed as a gain or a timeout) are refused naming the
// key and the range.
TEST(ExecutiveConfig, ValuesFarBeyondAnyJumpAreRefusedNamingTheRange) {
  struct Case {
    std::string from, to, key, expected;
  } cases[] = {
      {"max_kp_nm_per_rad: 3000.0", "max_kp_nm_per_rad: 1e308", "safety.max_kp_nm_per_rad", "(0, 10000] Nm/rad"},
      {"kp_nm_per_rad: [3000.0, 3000.0]", "kp_nm_per_rad: [1e308, 3000.0]", "thrust.kp_nm_per_rad",
       "expected gains in [0, 10000"},
      {"touchdown_timeout_s: ", "touchdown_timeout_s: 1e308 #", "flight.touchdown_timeout_s", "(0, 60] s"},
      {"observer_gain_per_s: 1000.0", "observer_gain_per_s: 1e308", "estimation.observer_gain_per_s",
       "(0, 30000] 1/s"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    const std::string e = error_of(replaced(shipped_text(), c.from, c.to));
    EXPECT_NE(e.find("exec.yaml:"), std::string::npos) << e;
    EXPECT_NE(e.find(c.key), std::string::npos) << e;
    EXPECT_NE(e.find(c.expected), std::string::npos) << e;
  }
}

TEST(ExecutiveConfig, MissingKeyIsRefused) {
  const std::string e = error_of(replaced(shipped_text(), "  liftoff_window_s: 0.04", ""));
  EXPECT_NE(e.find("thrust.liftoff_window_s"), std::string::npos) << e;
  const std::string h = error_of(replaced(shipped_text(), "  hop_blend_s: 0.1", ""));
  EXPECT_NE(h.find("foot_placement.hop_blend_s"), std::string::npos) << h;
}

TEST(ExecutiveConfig, MissingFileIsNamed) {
  try {
    load_executive_config("/nonexistent/executive.yaml");
    FAIL() << "loaded a missing file";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/executive.yaml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace springbok::fsm
