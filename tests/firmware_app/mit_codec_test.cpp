// The MIT drive protocol codec and the candump log format: exhaustive bit layout,
// clamping, special frames, and a randomised million frames through every decoder.
#include <random>

#include <gtest/gtest.h>

#include "springbok/firmware_app/mit_codec.hpp"

namespace springbok::firmware_app {
namespace {

const DriveRanges kRanges{};

// Every wire value of every field survives decode -> encode: the codec is exact on
// the values the bus can carry (16-bit position, 12-bit others).
TEST(MitCodec, EveryWireValueRoundTrips) {
  for (std::uint32_t u = 0; u < (1u << 16); ++u)
    ASSERT_EQ(encode_value(decode_value(u, kRanges.position_rad, 16), kRanges.position_rad, 16), u);
  for (const ValueRange* r : {&kRanges.velocity_rad_per_s, &kRanges.kp_nm_per_rad, &kRanges.kd_nm_s_per_rad, &kRanges.torque_nm})
    for (std::uint32_t u = 0; u < (1u << 12); ++u) ASSERT_EQ(encode_value(decode_value(u, *r, 12), *r, 12), u);
}

// Each field lands in its own bits (protocols.md's byte table), nothing else moves.
TEST(MitCodec, FieldsLandInTheirBits) {
  DriveCommand lo{kRanges.position_rad.min, kRanges.velocity_rad_per_s.min, kRanges.kp_nm_per_rad.min,
                  kRanges.kd_nm_s_per_rad.min, kRanges.torque_nm.min};
  EXPECT_EQ(encode_command(1, lo, kRanges).data, (std::array<std::uint8_t, 8>{0, 0, 0, 0, 0, 0, 0, 0}));
  auto with = [&](auto setter) {
    DriveCommand c = lo;
    setter(c);
    return encode_command(1, c, kRanges).data;
  };
  EXPECT_EQ(with([](DriveCommand& c) { c.position_rad = 12.5; }), (std::array<std::uint8_t, 8>{0xFF, 0xFF, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(with([](DriveCommand& c) { c.velocity_rad_per_s = 65; }), (std::array<std::uint8_t, 8>{0, 0, 0xFF, 0xF0, 0, 0, 0, 0}));
  EXPECT_EQ(with([](DriveCommand& c) { c.kp_nm_per_rad = 500; }), (std::array<std::uint8_t, 8>{0, 0, 0, 0x0F, 0xFF, 0, 0, 0}));
  EXPECT_EQ(with([](DriveCommand& c) { c.kd_nm_s_per_rad = 5; }), (std::array<std::uint8_t, 8>{0, 0, 0, 0, 0, 0xFF, 0xF0, 0}));
  EXPECT_EQ(with([](DriveCommand& c) { c.torque_ff_nm = 18; }), (std::array<std::uint8_t, 8>{0, 0, 0, 0, 0, 0, 0x0F, 0xFF}));
  const CanFrame f = encode_command(0x12, lo, kRanges);
  EXPECT_EQ(f.id, 0x12u);
  EXPECT_EQ(f.dlc, 8);
}

TEST(MitCodec, CommandsAndRepliesRoundTripToTheirQuantum) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> p(-12.5, 12.5), v(-65, 65), kp(0, 500), kd(0, 5), t(-18, 18);
  for (int i = 0; i < 10000; ++i) {
    const DriveCommand c{p(rng), v(rng), kp(rng), kd(rng), t(rng)};
    const DriveCommand back = decode_command(encode_command(3, c, kRanges), kRanges);
    // Truncation loses at most one quantum: range / (2^bits - 1).
    EXPECT_LE(c.position_rad - back.position_rad, 25.0 / 65535 + 1e-12);
    EXPECT_GE(c.position_rad - back.position_rad, -1e-12);
    EXPECT_NEAR(back.velocity_rad_per_s, c.velocity_rad_per_s, 130.0 / 4095);
    EXPECT_NEAR(back.kp_nm_per_rad, c.kp_nm_per_rad, 500.0 / 4095);
    EXPECT_NEAR(back.kd_nm_s_per_rad, c.kd_nm_s_per_rad, 5.0 / 4095);
    EXPECT_NEAR(back.torque_ff_nm, c.torque_ff_nm, 36.0 / 4095);
    const DriveReply r{7, p(rng), v(rng), t(rng)};
    const auto rb = decode_reply(encode_reply(7, r, kRanges), kRanges);
    ASSERT_TRUE(rb);
    EXPECT_EQ(rb->drive_id, 7);
    EXPECT_NEAR(rb->position_rad, r.position_rad, 25.0 / 65535);
    EXPECT_NEAR(rb->torque_nm, r.torque_nm, 36.0 / 4095);
  }
}

TEST(MitCodec, OutOfRangeAndNonFiniteValuesAreClampedNotWrapped) {
  EXPECT_EQ(encode_value(1e9, kRanges.torque_nm, 12), 4095u);
  EXPECT_EQ(encode_value(-1e9, kRanges.torque_nm, 12), 0u);
  EXPECT_EQ(encode_value(std::nan(""), kRanges.torque_nm, 12), 2047u);  // the middle: 0 Nm here
}

TEST(MitCodec, SpecialFramesAndNoCommandLooksLikeOne) {
  for (auto s : {SpecialCommand::kEnterMotorMode, SpecialCommand::kExitMotorMode, SpecialCommand::kSetZero}) {
    const CanFrame f = special_frame(2, s);
    ASSERT_TRUE(as_special(f));
    EXPECT_EQ(*as_special(f), s);
  }
  // Every field at its maximum with the torque's low byte FC..FE would be a mode change.
  for (double torque_bits : {4092.0, 4093.0, 4094.0}) {
    const DriveCommand c{12.5, 65, 500, 5, kRanges.torque_nm.min + torque_bits * 36.0 / 4095 + 1e-9};
    EXPECT_FALSE(as_special(encode_command(1, c, kRanges)));
  }
}

TEST(MitCodec, RepliesOfTheWrongLengthAreRefused) {
  CanFrame f;
  f.dlc = 8;
  std::string why;
  EXPECT_FALSE(decode_reply(f, kRanges, &why));
  EXPECT_NE(why.find("8 bytes"), std::string::npos);
}

// The optional 7th byte (bus voltage, 8 bits): written only when set, read back to
// its quantum (63.75 V / 255 = 0.25 V); 6-byte replies carry none.
TEST(MitCodec, BusVoltageByteRoundTrips) {
  for (std::uint32_t u = 0; u < 256; ++u)
    ASSERT_EQ(encode_value(decode_value(u, kRanges.bus_voltage_v, 8), kRanges.bus_voltage_v, 8), u);
  DriveReply r{2, 0.5, -1.0, 3.0};
  EXPECT_EQ(encode_reply(2, r, kRanges).dlc, 6);
  EXPECT_FALSE(decode_reply(encode_reply(2, r, kRanges), kRanges)->has_bus_voltage);
  r.has_bus_voltage = true;
  r.bus_voltage_v = 58.3;
  const CanFrame f = encode_reply(2, r, kRanges);
  EXPECT_EQ(f.dlc, 7);
  EXPECT_EQ(f.data[6], 233);  // floor(58.3 * 4)
  const auto back = decode_reply(f, kRanges);
  ASSERT_TRUE(back && back->has_bus_voltage);
  EXPECT_DOUBLE_EQ(back->bus_voltage_v, 58.25);
}

TEST(Candump, FormatAndParseRoundTrip) {
  const CanFrame f{0x123, 4, {0xDE, 0xAD, 0xBE, 0xEF, 0, 0, 0, 0}};
  const std::string line = format_candump_line(1699999999123456, "can0", f);
  EXPECT_EQ(line, "(1699999999.123456) can0 123#DEADBEEF");
  const auto back = parse_candump_line(line);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->timestamp_us, 1699999999123456);
  EXPECT_EQ(back->interface, "can0");
  EXPECT_EQ(back->frame, f);
}

TEST(Candump, MalformedLinesAreReportedWithAReason) {
  for (const char* bad : {"", "1699999999.123456 can0 123#00", "(1699.12) can0 123#00", "(1699999999.123456)can0 123#00",
                          "(1699999999.123456) can0 1234#00", "(1699999999.123456) can0 800#00", "(1699999999.123456) can0 12G#00",
                          "(1699999999.123456) can0 123#0", "(1699999999.123456) can0 123#000102030405060708",
                          "(1699999999.123456) can0 123#ZZ", "(x.123456) can0 123#00"}) {
    std::string why;
    EXPECT_FALSE(parse_candump_line(bad, &why)) << bad;
    EXPECT_FALSE(why.empty()) << bad;
  }
}

// A million random frames and lines through every decoder: no crash, no UB under the
// sanitizers (debug preset), every refusal with a reason, and valid frames round-trip.
TEST(Codec, RandomisedMillionFrames) {
  std::mt19937_64 rng(99);
  std::uniform_int_distribution<int> byte(0, 255), dlc(0, 8), id(0, 0x7FF), len(0, 40);
  const std::string alphabet = "()0123456789.#ABCDEFabcdefxyz can";
  int refused = 0;
  for (int i = 0; i < 1000000; ++i) {
    CanFrame f;
    f.id = static_cast<std::uint32_t>(id(rng));
    f.dlc = static_cast<std::uint8_t>(dlc(rng));
    for (int b = 0; b < f.dlc; ++b) f.data[b] = static_cast<std::uint8_t>(byte(rng));
    std::string why;
    if (!decode_reply(f, kRanges, &why)) {
      ++refused;
      ASSERT_FALSE(why.empty());
    }
    (void)as_special(f);
    const DriveCommand c = decode_command(f, kRanges);
    ASSERT_TRUE(std::isfinite(c.position_rad) && std::isfinite(c.torque_ff_nm));
    const auto parsed = parse_candump_line(format_candump_line(i, "can1", f));
    ASSERT_TRUE(parsed);
    ASSERT_EQ(parsed->frame, f);
    if (i % 10 == 0) {
      std::string junk;
      for (int k = len(rng); k > 0; --k) junk += alphabet[byte(rng) % alphabet.size()];
      std::string jwhy;
      if (!parse_candump_line(junk, &jwhy)) {
        ASSERT_FALSE(jwhy.empty());
      }
    }
  }
  EXPECT_GT(refused, 0);
}

}  // namespace
}  // namespace springbok::firmware_app
