// Fuzz target: candump log lines (can-utils' format, what replay reads). Each line is
// parsed or refused with a reason; a parsed data frame formats back to a line that
// parses to the same frame.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "springbok/firmware_app/can_frame.hpp"

namespace fw = springbok::firmware_app;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string line(text.substr(start, end - start));
    std::string why;
    const auto p = fw::parse_candump_line(line, &why);
    if (!p && why.empty()) __builtin_trap();
    if (p && !p->is_error) {
      const auto again =
          fw::parse_candump_line(fw::format_candump_line(p->timestamp_us, p->interface, p->frame));
      if (!again || !(again->frame == p->frame)) __builtin_trap();
    }
    start = end + 1;
  }
  return 0;
}
