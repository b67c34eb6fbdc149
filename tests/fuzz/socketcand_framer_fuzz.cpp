// Fuzz target: a socketcand byte stream (what a TCP peer sends) through the framer in
// chunks whose sizes come from the input, each framed message through the parser. A
// message is bounded and delimited by < and >, and every refusal has a reason.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "springbok/firmware_app/socketcand.hpp"

namespace fw = springbok::firmware_app;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::size_t chunk = 1 + data[0] % 64;
  const std::string_view stream(reinterpret_cast<const char*>(data + 1), size - 1);
  fw::SocketcandFramer framer;
  for (std::size_t at = 0; at < stream.size(); at += chunk) {
    std::string_view rest = stream.substr(at, chunk);
    while (!rest.empty()) {
      rest.remove_prefix(framer.feed(rest));
      const std::string_view m = framer.message();
      if (m.empty()) continue;
      if (m.size() > fw::SocketcandFramer::kMaxMessage || m.front() != '<' || m.back() != '>')
        __builtin_trap();
      std::string why;
      if (!fw::parse_socketcand_message(m, &why) && why.empty()) __builtin_trap();
      framer.clear_message();
    }
  }
  return 0;
}
