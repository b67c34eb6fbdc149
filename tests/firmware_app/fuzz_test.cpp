// Randomised inputs through every decoder a user or a bus can feed: socketcand lines
// (and raw byte streams into the framer), candump lines, CSV log rows and firmware
// configs. No crash, no undefined behaviour (run under the Debug+sanitizers preset too),
// every refusal with a reason, and what is accepted is consistent with its formatter.
// Mutations of valid inputs reach deep into the parsers; pure noise checks the guards.
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "springbok/firmware_app/firmware_config.hpp"
#include "springbok/firmware_app/run_log.hpp"
#include "springbok/firmware_app/socketcand.hpp"

namespace springbok::firmware_app {
namespace {

// A random edit of `s`: flip, insert, delete, duplicate, or splice a token.
std::string mutate(std::string s, std::mt19937_64& rng) {
  static const char* tokens[] = {" ", "<", ">", "#", ".", ":", "-", "0", "9", "F", "x", "\n", "nan", "1e999", "  ", "-0", "[", "]"};
  const int edits = 1 + static_cast<int>(rng() % 3);
  for (int e = 0; e < edits; ++e) {
    const std::size_t at = s.empty() ? 0 : rng() % (s.size() + 1);
    switch (rng() % 5) {
      case 0:
        if (!s.empty() && at < s.size()) s[at] = static_cast<char>(rng() % 256);
        break;
      case 1: s.insert(at, tokens[rng() % (sizeof tokens / sizeof *tokens)]); break;
      case 2:
        if (at < s.size()) s.erase(at, 1 + rng() % 3);
        break;
      case 3:
        if (at < s.size()) s.insert(at, s.substr(at, 1 + rng() % 8));
        break;
      default: s.insert(at, 1, static_cast<char>(' ' + rng() % 95)); break;
    }
  }
  return s;
}

CanFrame random_frame(std::mt19937_64& rng) {
  CanFrame f;
  f.id = static_cast<std::uint32_t>(rng() % 0x800);
  f.dlc = static_cast<std::uint8_t>(rng() % 9);
  for (int i = 0; i < f.dlc; ++i) f.data[i] = static_cast<std::uint8_t>(rng());
  return f;
}

TEST(Fuzz, AMillionSocketcandLines) {
  std::mt19937_64 rng(8);
  int accepted = 0, refused = 0;
  for (int i = 0; i < 1000000; ++i) {
    const CanFrame f = random_frame(rng);
    std::string line;
    switch (i % 4) {
      case 0: {
        char buf[64];
        format_socketcand_send(f, buf);
        line = buf;
        break;
      }
      case 1: line = format_socketcand_frame(f, static_cast<std::int64_t>(rng() % 4000000000000000ull)); break;
      case 2: line = "< error " + std::to_string(rng()) + " >"; break;
      default:
        for (int k = static_cast<int>(rng() % 60); k > 0; --k) line += static_cast<char>(rng() % 256);
    }
    const bool pristine = i % 8 < 2;  // a quarter left valid: they must parse back exactly
    if (!pristine) line = mutate(line, rng);
    std::string why;
    const auto m = parse_socketcand_message(line, &why);
    if (!m) {
      ++refused;
      ASSERT_FALSE(why.empty()) << line;
      ASSERT_FALSE(pristine) << line << ": " << why;
      continue;
    }
    ++accepted;
    if (pristine) {
      ASSERT_EQ(m->frame, f) << line;
    }
    if (m->kind == SocketcandMessage::Kind::kFrame && !m->is_error_frame) {
      // Whatever was accepted formats back to a line that parses to the same frame.
      const auto again = parse_socketcand_message(format_socketcand_frame(m->frame, m->timestamp_us));
      ASSERT_TRUE(again);
      ASSERT_EQ(again->frame, m->frame);
    }
  }
  EXPECT_GT(accepted, 250000);
  EXPECT_GT(refused, 250000);
}

TEST(Fuzz, RandomByteStreamsThroughTheFramer) {
  std::mt19937_64 rng(9);
  SocketcandFramer framer;
  std::uint64_t messages = 0;
  for (int i = 0; i < 200000; ++i) {
    std::string chunk;
    for (int k = static_cast<int>(rng() % 64); k > 0; --k) {
      const auto r = rng() % 10;
      chunk += r == 0 ? '<' : r == 1 ? '>' : static_cast<char>(rng() % 256);
    }
    std::string_view rest = chunk;
    while (!rest.empty()) {
      rest.remove_prefix(framer.feed(rest));
      const std::string_view m = framer.message();
      if (m.empty()) continue;
      ASSERT_LE(m.size(), SocketcandFramer::kMaxMessage);
      ASSERT_EQ(m.front(), '<');
      ASSERT_EQ(m.back(), '>');
      (void)parse_socketcand_message(m);
      framer.clear_message();
      ++messages;
    }
  }
  EXPECT_GT(messages, 10000u);
  EXPECT_GT(framer.oversized(), 0u);
}

TEST(Fuzz, AMillionCandumpLines) {
  std::mt19937_64 rng(10);
  int refused = 0;
  for (int i = 0; i < 1000000; ++i) {
    const CanFrame f = random_frame(rng);
    const std::int64_t t = static_cast<std::int64_t>(rng() % 4000000000000000ull);
    std::string line = i % 3 == 0 ? format_candump_error_line(t, "can0", static_cast<std::uint32_t>(rng() % 0x200))
                                  : format_candump_line(t, "can0", f);
    const bool pristine = i % 4 == 0;
    if (!pristine) line = mutate(line, rng);
    std::string why;
    const auto p = parse_candump_line(line, &why);
    if (!p) {
      ++refused;
      ASSERT_FALSE(why.empty()) << line;
      ASSERT_FALSE(pristine) << line << ": " << why;
      continue;
    }
    if (!p->is_error) {
      const auto again = parse_candump_line(format_candump_line(p->timestamp_us, p->interface, p->frame));
      ASSERT_TRUE(again) << line;
      ASSERT_EQ(again->frame, p->frame);
    }
  }
  EXPECT_GT(refused, 300000);
}

TEST(Fuzz, TwoHundredThousandCsvRows) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> x(-1e3, 1e3);
  int refused = 0;
  char buf[1024];
  for (int i = 0; i < 200000; ++i) {
    TickRecord r;
    r.tick = rng() % 100000;
    r.inputs.time_s = x(rng);
    r.inputs.joints[0].position_rad = x(rng);
    r.outputs.joints[1].torque_ff_nm = x(rng);
    r.outputs.phase = static_cast<fsm::Phase>(rng() % 9);
    const std::size_t n = format_csv_row(r, buf, sizeof buf);
    ASSERT_GT(n, 0u);
    const bool pristine = i % 4 == 0;
    std::string line(buf, n);
    if (!pristine) line = mutate(line, rng);
    TickRecord back;
    std::string why;
    if (!parse_csv_row(line, back, &why)) {
      ++refused;
      ASSERT_FALSE(why.empty());
      ASSERT_FALSE(pristine) << line << ": " << why;
    } else if (pristine) {
      ASSERT_EQ(back.inputs.time_s, r.inputs.time_s);
      ASSERT_EQ(back.outputs.joints[1].torque_ff_nm, r.outputs.joints[1].torque_ff_nm);
    }
  }
  EXPECT_GT(refused, 50000);
}

// The YAML parser dominates here (~0.8 ms a document): 10000 mutated configs, each
// either loaded or refused with a located message.
TEST(Fuzz, TenThousandMutatedConfigs) {
  std::ifstream in(SPRINGBOK_CONFIG_DIR "/firmware.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string base = ss.str();
  std::mt19937_64 rng(12);
  int refused = 0, located = 0;
  for (int i = 0; i < 10000; ++i) {
    const std::string text = mutate(base, rng);
    try {
      parse_firmware_config(text, "fuzz.yaml");
    } catch (const model::ConfigError& e) {
      ++refused;
      ASSERT_NE(std::string(e.what()).find("fuzz.yaml"), std::string::npos);
      located += e.line() > 0;
    }
  }
  // Most single edits of a 90-line file land in comments or change nothing a
  // reader checks; those that matter are refused, nearly all with a line.
  EXPECT_GT(refused, 1000);
  EXPECT_GT(located, refused * 9 / 10);
}

}  // namespace
}  // namespace springbok::firmware_app
