// Fuzz target: the MIT codec on any frame a bus can carry (input: the id's low byte,
// the dlc modulo 9, then the data bytes): decoding a reply either succeeds with finite values or is
// refused with a reason, and a decoded command re-encodes to an 8-byte command frame.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "springbok/firmware_app/mit_codec.hpp"

namespace fw = springbok::firmware_app;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  fw::CanFrame f;
  f.id = data[0];
  f.dlc = static_cast<std::uint8_t>(data[1] % 9);
  for (std::size_t i = 0; i < f.dlc && i + 2 < size; ++i) f.data[i] = data[i + 2];
  const fw::DriveRanges ranges = fw::DriveRanges{};
  std::string why;
  const auto reply = fw::decode_reply(f, ranges, &why);
  if (!reply && why.empty()) __builtin_trap();  // every refusal has a reason
  if (reply && (!std::isfinite(reply->position_rad) || !std::isfinite(reply->velocity_rad_per_s) ||
                !std::isfinite(reply->torque_nm)))
    __builtin_trap();
  const fw::DriveCommand c = fw::decode_command(f, ranges);
  const fw::CanFrame again = fw::encode_command(f.id, c, ranges);
  if (again.dlc != 8) __builtin_trap();
  (void)fw::as_special(f);
  return 0;
}
