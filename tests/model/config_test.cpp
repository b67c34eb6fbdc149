// The strict leg-config loader: the real file loads; every kind of bad input is
// refused with the file, the line and the exact key path in the message.
#include <cstdio>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "springbok/model/leg_config.hpp"

namespace springbok::model {
namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string kGood = read_file(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");

struct Mutation {
  std::string text;
  int line = 0;  // 1-based line of the mutated text
};

// Replaces the `occurrence`-th line that starts with `line_prefix` by `replacement`.
Mutation replace_line(const std::string& line_prefix, const std::string& replacement, int occurrence = 1) {
  std::istringstream in(kGood);
  std::ostringstream out;
  std::string line;
  int n = 0, seen = 0, at = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.rfind(line_prefix, 0) == 0 && ++seen == occurrence) {
      line = replacement;
      at = n;
    }
    out << line << "\n";
  }
  EXPECT_GT(at, 0) << "no line starts with '" << line_prefix << "'";
  return {out.str(), at};
}

int line_count(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

ConfigError refusal(const std::string& text) {
  try {
    parse_leg_config(text, "bad.yaml");
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "config was accepted";
  return ConfigError("", 0, 0, "", "");
}

void expect_refused(const Mutation& m, const std::string& key, const std::string& expected_words) {
  const ConfigError e = refusal(m.text);
  EXPECT_EQ(e.file(), "bad.yaml");
  EXPECT_EQ(e.key_path(), key) << e.what();
  EXPECT_EQ(e.line(), m.line) << e.what();
  const std::string msg = e.what();
  EXPECT_NE(msg.find("bad.yaml:" + std::to_string(m.line) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find(key), std::string::npos) << msg;
  EXPECT_NE(msg.find(expected_words), std::string::npos) << msg;
}

TEST(LegConfig, TheShippedConfigLoadsWithThePapersNumbers) {
  const LegConfig c = load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");
  EXPECT_DOUBLE_EQ(c.base.mass_kg + c.femur.mass_kg + c.shin.mass_kg, 7.3800519 + 3.3712777 + 1.3106594);
  EXPECT_DOUBLE_EQ(c.thigh_length_m + c.shank_length_m, 0.751);
  EXPECT_EQ(c.joints[1].axis_sign, -1);
  EXPECT_DOUBLE_EQ(c.actuators[1].static_friction_nm, 10.72);
  EXPECT_DOUBLE_EQ(c.actuators[0].eta(), 0.02);
  EXPECT_DOUBLE_EQ(c.friction_coefficient, 0.6);
}

TEST(LegConfig, UnknownKeyAppendedAtTheEnd) {
  const Mutation m{kGood + "gravity_mps2_typo: 9.81\n", line_count(kGood) + 1};
  expect_refused(m, "gravity_mps2_typo", "unknown key");
}
TEST(LegConfig, MisspeltNestedKeyBesideTheRealOne) {
  const Mutation m = replace_line("    izz_kgm2: 0.0015274", "    izz_kgm2: 0.0015274\n    iyy_kg_m2: 0.04");
  expect_refused({m.text, m.line + 1}, "bodies.shin.iyy_kg_m2", "unknown key");  // the inserted second line
}
// A repeated key is refused at the repeat, naming the first's line: yaml-cpp keeps both
// and the reader used to take the first silently (mass_kg 7.38 then 100 -> 7.38).
TEST(LegConfig, DuplicateKeyIsRefusedNamingTheFirst) {
  const std::string first = "    mass_kg: 7.3800519";
  const Mutation m = replace_line(first, first + "\n    mass_kg: 100");
  expect_refused({m.text, m.line + 1}, "bodies.base.mass_kg", "duplicate key (first at line " + std::to_string(m.line) + ")");
  const Mutation appended{kGood + "  friction_coefficient: 0.9\n", line_count(kGood) + 1};  // into contact:, the last map
  expect_refused(appended, "contact.friction_coefficient", "duplicate key (first at line");
}
// A list or a map as a key is refused in the config error format (was: exit 1,
// "yaml-cpp: error at line 9, column 1: bad conversion").
TEST(LegConfig, AKeyThatIsAListOrAMapIsRefused) {
  for (const std::string key : {"[a, b]", "{a: 1}"}) {
    const Mutation top = replace_line("bodies:", key + ": 1\nbodies:");
    const ConfigError e = refusal(top.text);
    EXPECT_EQ(e.line(), top.line) << e.what();
    EXPECT_EQ(e.column(), 1) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.yaml:" + std::to_string(top.line) + ":1: a key must be a plain string"),
              std::string::npos) << e.what();
  }
  const Mutation nested = replace_line("    mass_kg: 7.3800519", "    mass_kg: 7.3800519\n    [x]: 2");
  const ConfigError e = refusal(nested.text);
  EXPECT_EQ(e.line(), nested.line + 1) << e.what();
  EXPECT_EQ(e.key_path(), "bodies.base") << e.what();
  EXPECT_NE(std::string(e.what()).find("a key must be a plain string"), std::string::npos) << e.what();
}
TEST(LegConfig, YamlSyntaxError) {
  const Mutation m = replace_line("    com_m: [-1.78e-5, -0.222821]", "    com_m: [-1.78e-5, -0.222821");
  const ConfigError e = refusal(m.text);
  EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos) << e.what();
  // yaml-cpp reports an unclosed flow sequence where it gives up: at or after its line.
  EXPECT_GE(e.line(), m.line) << e.what();
  EXPECT_LE(e.line(), m.line + 2) << e.what();
}
TEST(LegConfig, MissingKey) {
  // Dropping the knee actuator's Kt (its first key): reported where the knee's map now
  // starts, the line after the removed one.
  const Mutation m = replace_line("    kt_nm_per_a: 0.045", "", 2);
  expect_refused({m.text, m.line + 1}, "actuators.knee.kt_nm_per_a", "missing required key");
}
TEST(LegConfig, WrongType) {
  expect_refused(replace_line("    mass_kg: 7.3800519", "    mass_kg: heavy"), "bodies.base.mass_kg", "expected a number");
}
TEST(LegConfig, MapWhereANumberIsExpected) {
  expect_refused(replace_line("    mass_kg: 1.3106594", "    mass_kg: {value: 1.31}"), "bodies.shin.mass_kg",
                 "expected a number, got a map");
}
TEST(LegConfig, NaN) {
  expect_refused(replace_line("gravity_mps2:", "gravity_mps2: .nan"), "gravity_mps2", "finite");
}
TEST(LegConfig, Infinity) {
  expect_refused(replace_line("  capacity_ah:", "  capacity_ah: .inf"), "battery.capacity_ah", "finite");
}
TEST(LegConfig, NonPositiveMass) {
  expect_refused(replace_line("    mass_kg: 3.3712777", "    mass_kg: 0"), "bodies.femur.mass_kg", "positive");
}
TEST(LegConfig, NegativeInertia) {
  expect_refused(replace_line("    iyy_kgm2: 0.040269", "    iyy_kgm2: -0.040269"), "bodies.shin.iyy_kgm2", "positive");
}
TEST(LegConfig, InertiaThatNoBodyCanHave) {
  expect_refused(replace_line("    izz_kgm2: 0.0040", "    izz_kgm2: 0.2"), "bodies.femur.izz_kgm2", "principal moments");
}
TEST(LegConfig, LowerLimitAboveUpper) {
  expect_refused(replace_line("    position_limits_rad:", "    position_limits_rad: [2.4, -2.4]", 2),
                 "joints.knee.position_limits_rad", "lower < upper");
}
TEST(LegConfig, NonPositiveTorqueConstant) {
  expect_refused(replace_line("    kt_nm_per_a:", "    kt_nm_per_a: 0", 1), "actuators.hip.kt_nm_per_a", "positive");
}
TEST(LegConfig, NegativeResistance) {
  expect_refused(replace_line("    phase_resistance_ohm:", "    phase_resistance_ohm: -0.09", 2),
                 "actuators.knee.phase_resistance_ohm", "non-negative");
}
TEST(LegConfig, NegativeFriction) {
  expect_refused(replace_line("    static_friction_nm:", "    static_friction_nm: -3.24", 1),
                 "actuators.hip.static_friction_nm", "non-negative");
}
TEST(LegConfig, NegativeFrictionCoefficient) {
  expect_refused(replace_line("  friction_coefficient:", "  friction_coefficient: -0.6"), "contact.friction_coefficient",
                 "non-negative");
}
TEST(LegConfig, WrongListLength) {
  expect_refused(replace_line("    com_m: [-6.05e-6, 0.06051]", "    com_m: [-6.05e-6, 0.0, 0.06051]"), "bodies.base.com_m",
                 "list of 2 numbers");
}
TEST(LegConfig, NonNumberInsideAList) {
  expect_refused(replace_line("    com_m: [9.2e-7, -0.187301]", "    com_m: [9.2e-7, minus]"), "bodies.shin.com_m[1]",
                 "expected a number");
}
TEST(LegConfig, AxisSignNeitherPlusNorMinusOne) {
  expect_refused(replace_line("    axis_sign: -1", "    axis_sign: 0"), "joints.knee.axis_sign", "+1 or -1");
}
TEST(LegConfig, ContinuousCurrentAbovePeak) {
  expect_refused(replace_line("    continuous_current_a:", "    continuous_current_a: 60.0", 1),
                 "actuators.hip.continuous_current_a", "at most peak_current_a");
}
TEST(LegConfig, NonPositiveGearRatio) {
  expect_refused(replace_line("    gear_ratio:", "    gear_ratio: -50", 2), "actuators.knee.gear_ratio", "positive");
}
TEST(LegConfig, TopLevelMustBeAMap) {
  const ConfigError e = refusal("- just\n- a list\n");
  EXPECT_NE(std::string(e.what()).find("expected a YAML map at the top level"), std::string::npos) << e.what();
}
TEST(LegConfig, MissingFileAndDirectoryAreNamed) {
  try {
    load_leg_config("/nonexistent/leg.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/leg.yaml"), std::string::npos);
  }
  try {
    load_leg_config(SPRINGBOK_CONFIG_DIR);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos) << e.what();
  }
}

// Values a leg of this class cannot have are refused naming the range, not only a
// wrong sign: a 1e100 m shank gave NaN rows in the impact map with exit 0.
TEST(LegConfig, ValuesFarBeyondAnyLegAreRefusedNamingTheRange) {
  expect_refused(replace_line("  shank_length_m:", "  shank_length_m: 1.0e100"),
                 "segments.shank_length_m", "expected a number in (0, 2] m, got 1e+100");
  expect_refused(replace_line("gravity_mps2:", "gravity_mps2: 1.0e308"), "gravity_mps2",
                 "expected a number in (0, 30] m/s^2");
  expect_refused(replace_line("    mass_kg:", "    mass_kg: 1.0e308"), "bodies.base.mass_kg",
                 "expected a number in (0, 100] kg");
  expect_refused(replace_line("  friction_coefficient:", "  friction_coefficient: 50"),
                 "contact.friction_coefficient", "expected a number in [0, 2], got 50");
}

// Anchors and aliases are refused at their line before any tree is built: nested aliases
// grow the tree about tenfold per level (nine levels of ten in a few hundred bytes kept
// the key checks busy for minutes), and no config needs them.
TEST(LegConfig, AnchorsAndAliasesAreRefusedAtTheirLine) {
  std::ostringstream laughs;
  laughs << "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level <= 9; ++level) {
    laughs << "a" << level << ": &a" << level << " [";
    for (int i = 0; i < 10; ++i) laughs << (i ? ", " : "") << "*a" << level - 1;
    laughs << "]\n";
  }
  const ConfigError e = refusal(laughs.str());
  EXPECT_EQ(e.line(), 1) << e.what();
  EXPECT_NE(std::string(e.what()).find("without anchors or aliases, got an anchor"),
            std::string::npos)
      << e.what();

  // The anchor is refused where it stands: an alias needs one before it (yaml-cpp
  // refuses an alias to an unknown anchor as a syntax error).
  const Mutation anchored = replace_line("  base:", "  base: &base_body");
  const ConfigError a = refusal(anchored.text + "copy: *base_body\n");
  EXPECT_EQ(a.line(), anchored.line) << a.what();
  EXPECT_NE(std::string(a.what()).find("got an anchor (&name)"), std::string::npos) << a.what();
}

// A config is read only from a regular file of at most 1 MiB: /dev/zero used to be read
// past 1 GB until the allocation failed.
TEST(LegConfig, DevicesAndOversizedFilesAreRefusedBeforeReading) {
  try {
    load_leg_config("/dev/zero");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/zero: expected a regular YAML file"),
              std::string::npos)
        << e.what();
  }
  const std::string big = ::testing::TempDir() + "/springbok_oversized_leg.yaml";
  {
    std::ofstream f(big, std::ios::binary);
    f << kGood << "# " << std::string(1 << 20, 'x') << "\n";
  }
  try {
    load_leg_config(big);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("expected a config file of at most 1048576 bytes"),
              std::string::npos)
        << e.what();
  }
  std::remove(big.c_str());
}

}  // namespace
}  // namespace springbok::model
