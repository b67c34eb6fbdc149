#include "springbok/firmware_app/can_frame.hpp"

#include <charconv>
#include <cstdio>

namespace springbok::firmware_app {

std::string format_candump_line(std::int64_t timestamp_us, std::string_view interface, const CanFrame& f) {
  char head[48];
  const long long seconds = timestamp_us / 1000000, micros = timestamp_us % 1000000;
  std::snprintf(head, sizeof head, "(%lld.%06lld) ", seconds, micros);
  char id[8];
  std::snprintf(id, sizeof id, "%03X#", static_cast<unsigned>(f.id));
  std::string line = head;
  line += interface;
  line += ' ';
  line += id;
  static const char* hex = "0123456789ABCDEF";
  for (int i = 0; i < f.dlc && i < 8; ++i) {
    line += hex[f.data[i] >> 4];
    line += hex[f.data[i] & 0xF];
  }
  return line;
}

std::string format_candump_error_line(std::int64_t timestamp_us, std::string_view interface, std::uint32_t error_classes) {
  char buf[48];
  const long long seconds = timestamp_us / 1000000, micros = timestamp_us % 1000000;
  std::snprintf(buf, sizeof buf, "(%lld.%06lld) ", seconds, micros);
  std::string line = buf;
  line += interface;
  std::snprintf(buf, sizeof buf, " %08X#0000000000000000", static_cast<unsigned>(0x20000000u | (error_classes & 0x1FFFFFFFu)));
  return line + buf;
}

namespace {
bool fail(std::string* error, const std::string& why) {
  if (error) *error = why;
  return false;
}
int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
bool parse(std::string_view s, CandumpLine& out, std::string* error) {
  // (SECONDS.MICROS)
  if (s.empty() || s[0] != '(') return fail(error, "expected '(' opening the timestamp");
  const auto close = s.find(')');
  const auto dot = s.find('.');
  if (close == std::string_view::npos || dot == std::string_view::npos || dot > close)
    return fail(error, "expected a timestamp (SECONDS.MICROSECONDS)");
  long long sec = 0, usec = 0;
  const auto r1 = std::from_chars(s.data() + 1, s.data() + dot, sec);
  const auto r2 = std::from_chars(s.data() + dot + 1, s.data() + close, usec);
  if (r1.ec != std::errc() || r1.ptr != s.data() + dot || r2.ec != std::errc() || r2.ptr != s.data() + close ||
      close - dot - 1 != 6 || sec < 0 || sec > 4'000'000'000LL)
    return fail(error, "expected a timestamp with six digits of microseconds");
  out.timestamp_us = sec * 1000000 + usec;
  // " IFACE "
  std::string_view rest = s.substr(close + 1);
  if (rest.empty() || rest[0] != ' ') return fail(error, "expected a space after the timestamp");
  rest.remove_prefix(1);
  const auto space = rest.find(' ');
  if (space == std::string_view::npos || space == 0 || space > 15) return fail(error, "expected an interface name");
  out.interface = std::string(rest.substr(0, space));
  rest.remove_prefix(space + 1);
  // ID#DATA
  const auto hash = rest.find('#');
  if (hash == std::string_view::npos || (hash != 3 && hash != 8))
    return fail(error, "expected a 3-digit standard id (or an 8-digit error-frame id) and '#'");
  std::uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int h = hex_value(rest[i]);
    if (h < 0) return fail(error, "expected hexadecimal digits in the id");
    id = id * 16 + static_cast<std::uint32_t>(h);
  }
  if (hash == 8) {
    if (!(id & 0x20000000u) || (id & 0xC0000000u)) return fail(error, "an 8-digit id must be an error frame (flag 0x20000000)");
    out.is_error = true;
    out.error_classes = id & 0x1FFFFFFFu;
    id = 0;
  } else if (id > 0x7FF) {
    return fail(error, "standard id above 0x7FF");
  }
  out.frame.id = id;
  std::string_view data = rest.substr(hash + 1);
  while (!data.empty() && (data.back() == '\n' || data.back() == '\r')) data.remove_suffix(1);
  if (data.size() % 2 != 0 || data.size() > 16) return fail(error, "expected 0 to 8 data bytes as hex pairs");
  out.frame.dlc = static_cast<std::uint8_t>(data.size() / 2);
  out.frame.data = {};
  for (std::size_t i = 0; i < data.size(); i += 2) {
    const int hi = hex_value(data[i]), lo = hex_value(data[i + 1]);
    if (hi < 0 || lo < 0) return fail(error, "expected hexadecimal data bytes");
    out.frame.data[i / 2] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  return true;
}
}  // namespace

std::optional<CandumpLine> parse_candump_line(std::string_view line, std::string* error) {
  CandumpLine out;
  if (!parse(line, out, error)) return std::nullopt;
  return out;
}

}  // namespace springbok::firmware_app
