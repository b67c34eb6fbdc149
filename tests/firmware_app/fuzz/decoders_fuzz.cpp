// libFuzzer target over every decoder of firmware_app that reads outside input: the
// first byte picks the decoder, the rest is its input. Built only with clang
// (tests/firmware_app/CMakeLists.txt), with ASan and UBSan:
//   build/fw-fuzz/tests/firmware_app/firmware_app_fuzz -max_total_time=60
#include <cstddef>
#include <cstdint>
#include <string>

#include "springbok/firmware_app/can_frame.hpp"
#include "springbok/firmware_app/firmware_config.hpp"
#include "springbok/firmware_app/mit_codec.hpp"
#include "springbok/firmware_app/run_log.hpp"
#include "springbok/firmware_app/socketcand.hpp"

namespace fw = springbok::firmware_app;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string in(reinterpret_cast<const char*>(data + 1), size - 1);
  std::string why;
  switch (data[0] % 6) {
    case 0: {
      const auto m = fw::parse_socketcand_message(in, &why);
      if (!m && why.empty()) __builtin_trap();  // every refusal has a reason
      break;
    }
    case 1: {
      const auto p = fw::parse_candump_line(in, &why);
      if (!p && why.empty()) __builtin_trap();
      break;
    }
    case 2: {
      fw::TickRecord r;
      if (!fw::parse_csv_row(in, r, &why) && why.empty()) __builtin_trap();
      break;
    }
    case 3: {
      try {
        fw::parse_firmware_config(in, "fuzz.yaml");
      } catch (const springbok::model::ConfigError&) {
      }
      break;
    }
    case 4: {
      fw::SocketcandFramer framer;
      std::string_view rest = in;
      while (!rest.empty()) {
        rest.remove_prefix(framer.feed(rest));
        if (!framer.message().empty()) {
          (void)fw::parse_socketcand_message(framer.message());
          framer.clear_message();
        }
      }
      break;
    }
    default: {
      fw::CanFrame f;
      f.dlc = static_cast<std::uint8_t>(in.size() > 8 ? 8 : in.size());
      for (std::size_t i = 0; i < f.dlc; ++i) f.data[i] = static_cast<std::uint8_t>(in[i]);
      (void)fw::decode_reply(f, fw::DriveRanges{}, &why);
      (void)fw::decode_command(f, fw::DriveRanges{});
      (void)fw::as_special(f);
    }
  }
  return 0;
}
