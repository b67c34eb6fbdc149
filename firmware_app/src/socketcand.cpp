#include "springbok/firmware_app/socketcand.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace springbok::firmware_app {

namespace {

bool fail(std::string* error, const char* why) {
  if (error) *error = why;
  return false;
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Splits on single or repeated spaces; at most N tokens (the rest is one more token).
struct Tokens {
  static constexpr int kMax = 12;
  std::string_view t[kMax];
  int n = 0;
  bool overflow = false;
};
Tokens tokenize(std::string_view s) {
  Tokens out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && s[i] == ' ') ++i;
    if (i >= s.size()) break;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ') ++j;
    if (out.n == Tokens::kMax) {
      out.overflow = true;
      break;
    }
    out.t[out.n++] = s.substr(i, j - i);
    i = j;
  }
  return out;
}

bool parse_hex_u32(std::string_view s, std::uint32_t& out) {
  if (s.empty() || s.size() > 8) return false;
  std::uint32_t v = 0;
  for (char c : s) {
    const int h = hex_digit(c);
    if (h < 0) return false;
    v = v * 16 + static_cast<std::uint32_t>(h);
  }
  out = v;
  return true;
}

bool parse_id(std::string_view s, SocketcandMessage& m, std::string* error) {
  std::uint32_t id = 0;
  if (!parse_hex_u32(s, id)) return fail(error, "expected a hexadecimal CAN id of 1 to 8 digits");
  if (id & bus_error::kErrorFlag) {
    m.is_error_frame = true;
    m.error_classes = id & 0x1FFFFFFFu;
    m.frame.id = 0;
    return true;
  }
  if (id > 0x7FF) return fail(error, "CAN id above 0x7FF (only standard 11-bit ids are used on this bus)");
  m.frame.id = id;
  return true;
}

bool parse_timestamp(std::string_view s, std::int64_t& out_us) {
  const auto dot = s.find('.');
  if (dot == std::string_view::npos || dot == 0 || dot > 10 || s.size() - dot - 1 != 6) return false;
  std::int64_t sec = 0, usec = 0;
  for (std::size_t i = 0; i < dot; ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
    sec = sec * 10 + (s[i] - '0');
  }
  for (std::size_t i = dot + 1; i < s.size(); ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
    usec = usec * 10 + (s[i] - '0');
  }
  out_us = sec * 1000000 + usec;
  return true;
}

bool parse(std::string_view s, SocketcandMessage& m, std::string* error) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\n' || s.front() == '\r' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\n' || s.back() == '\r' || s.back() == '\t')) s.remove_suffix(1);
  if (s.size() < 2 || s.front() != '<' || s.back() != '>') return fail(error, "expected a message between '<' and '>'");
  const std::string_view inner = s.substr(1, s.size() - 2);
  if (inner.find_first_of("<>") != std::string_view::npos) return fail(error, "unexpected '<' or '>' inside a message");
  const Tokens t = tokenize(inner);
  if (t.n == 0) return fail(error, "empty message");
  const std::string_view verb = t.t[0];
  if (verb == "hi" || verb == "ok" || verb == "rawmode") {
    if (t.n != 1) return fail(error, "unexpected words after hi/ok/rawmode");
    m.kind = verb == "hi" ? SocketcandMessage::Kind::kHi
             : verb == "ok" ? SocketcandMessage::Kind::kOk
                            : SocketcandMessage::Kind::kRawMode;
    return true;
  }
  if (verb == "open") {
    if (t.n != 2 || t.t[1].size() > 15) return fail(error, "expected '< open BUS >' with a bus name of up to 15 characters");
    m.kind = SocketcandMessage::Kind::kOpen;
    m.text = std::string(t.t[1]);
    return true;
  }
  if (verb == "error") {
    m.kind = SocketcandMessage::Kind::kError;
    const auto start = inner.find("error") + 5;
    std::string_view rest = inner.substr(start);
    while (!rest.empty() && rest.front() == ' ') rest.remove_prefix(1);
    while (!rest.empty() && rest.back() == ' ') rest.remove_suffix(1);
    m.text = std::string(rest);
    return true;
  }
  if (verb == "send") {
    if (t.n < 3 || t.overflow) return fail(error, "expected '< send ID DLC B0 .. >'");
    m.kind = SocketcandMessage::Kind::kSend;
    if (!parse_id(t.t[1], m, error)) return false;
    if (m.is_error_frame) return fail(error, "a host cannot send an error frame");
    if (t.t[2].size() != 1 || t.t[2][0] < '0' || t.t[2][0] > '8') return fail(error, "expected a decimal DLC of 0 to 8");
    const int dlc = t.t[2][0] - '0';
    if (t.n - 3 != dlc) return fail(error, "the number of data bytes disagrees with the DLC");
    m.frame.dlc = static_cast<std::uint8_t>(dlc);
    for (int i = 0; i < dlc; ++i) {
      const std::string_view b = t.t[3 + i];
      std::uint32_t v = 0;
      if (b.size() > 2 || !parse_hex_u32(b, v)) return fail(error, "expected data bytes as one or two hex digits");
      m.frame.data[i] = static_cast<std::uint8_t>(v);
    }
    return true;
  }
  if (verb == "frame") {
    if (t.n < 3 || t.n > 4) return fail(error, "expected '< frame ID SECONDS.MICROSECONDS DATA >'");
    m.kind = SocketcandMessage::Kind::kFrame;
    if (!parse_id(t.t[1], m, error)) return false;
    if (!parse_timestamp(t.t[2], m.timestamp_us)) return fail(error, "expected a timestamp SECONDS.MICROSECONDS (six digits)");
    const std::string_view data = t.n == 4 ? t.t[3] : std::string_view();
    if (data.size() % 2 != 0 || data.size() > 16) return fail(error, "expected 0 to 8 data bytes as hex pairs");
    m.frame.dlc = static_cast<std::uint8_t>(data.size() / 2);
    for (std::size_t i = 0; i < data.size(); i += 2) {
      const int hi = hex_digit(data[i]), lo = hex_digit(data[i + 1]);
      if (hi < 0 || lo < 0) return fail(error, "expected hexadecimal data bytes");
      m.frame.data[i / 2] = static_cast<std::uint8_t>(hi * 16 + lo);
    }
    return true;
  }
  return fail(error, "unknown socketcand message (expected hi, ok, open, rawmode, send, frame or error)");
}

}  // namespace

std::optional<SocketcandMessage> parse_socketcand_message(std::string_view message, std::string* error) {
  SocketcandMessage m;
  if (!parse(message, m, error)) return std::nullopt;
  return m;
}

std::size_t format_socketcand_send(const CanFrame& f, char (&out)[64]) {
  static const char* hex = "0123456789ABCDEF";
  int n = std::snprintf(out, sizeof out, "< send %X %u", static_cast<unsigned>(f.id & 0x7FF), static_cast<unsigned>(f.dlc > 8 ? 8 : f.dlc));
  for (int i = 0; i < f.dlc && i < 8; ++i) {
    out[n++] = ' ';
    out[n++] = hex[f.data[i] >> 4];
    out[n++] = hex[f.data[i] & 0xF];
  }
  out[n++] = ' ';
  out[n++] = '>';
  out[n] = '\0';
  return static_cast<std::size_t>(n);
}

std::string format_socketcand_frame(const CanFrame& f, std::int64_t timestamp_us) {
  char buf[80];
  int n = std::snprintf(buf, sizeof buf, "< frame %X %lld.%06lld ", static_cast<unsigned>(f.id),
                        static_cast<long long>(timestamp_us / 1000000), static_cast<long long>(timestamp_us % 1000000));
  static const char* hex = "0123456789ABCDEF";
  for (int i = 0; i < f.dlc && i < 8; ++i) {
    buf[n++] = hex[f.data[i] >> 4];
    buf[n++] = hex[f.data[i] & 0xF];
  }
  buf[n++] = ' ';
  buf[n++] = '>';
  return std::string(buf, static_cast<std::size_t>(n));
}

std::size_t SocketcandFramer::feed(std::string_view bytes) {
  std::size_t i = 0;
  while (i < bytes.size() && !complete_) {
    const char c = bytes[i++];
    if (!in_message_) {
      if (c == '<') {
        in_message_ = true;
        skipping_ = false;
        len_ = 0;
        buf_[len_++] = c;
      }
      continue;  // bytes between messages (whitespace) are ignored
    }
    if (skipping_) {
      if (c == '>') in_message_ = false;
      continue;
    }
    if (len_ == kMaxMessage) {
      ++oversized_;
      skipping_ = true;
      if (c == '>') in_message_ = false;
      continue;
    }
    buf_[len_++] = c;
    if (c == '>') {
      in_message_ = false;
      complete_ = true;
    }
  }
  return i;
}

namespace {

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string where(const SocketcandOptions& o) { return "socketcand " + o.host + ":" + std::to_string(o.port); }

// Reads one whole message within the deadline (handshake only; blocking allowed).
std::string read_message(int fd, SocketcandFramer& framer, const SocketcandOptions& o, const char* step) {
  const std::int64_t deadline = now_us() + static_cast<std::int64_t>(o.reply_timeout_s * 1e6);
  char c;
  while (true) {
    const std::int64_t left_ms = (deadline - now_us()) / 1000;
    if (left_ms <= 0) throw TransportError(where(o) + ": no answer to " + step + " within " + std::to_string(o.reply_timeout_s) + " s");
    pollfd p{fd, POLLIN, 0};
    const int r = poll(&p, 1, static_cast<int>(left_ms));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) continue;
    const ssize_t got = ::recv(fd, &c, 1, 0);
    if (got == 0) throw TransportError(where(o) + ": the server closed the connection during " + step);
    if (got < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      throw TransportError(where(o) + ": " + step + ": " + std::strerror(errno));
    }
    framer.feed(std::string_view(&c, 1));
    if (!framer.message().empty()) {
      std::string m(framer.message());
      framer.clear_message();
      return m;
    }
  }
}

void send_all(int fd, const std::string& s, const SocketcandOptions& o) {
  std::size_t off = 0;
  while (off < s.size()) {
    const ssize_t w = ::send(fd, s.data() + off, s.size() - off, MSG_NOSIGNAL);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw TransportError(where(o) + ": sending '" + s + "': " + std::strerror(errno));
    }
    off += static_cast<std::size_t>(w);
  }
}

void expect(int fd, SocketcandFramer& framer, const SocketcandOptions& o, SocketcandMessage::Kind kind, const char* step) {
  const std::string m = read_message(fd, framer, o, step);
  std::string why;
  const auto parsed = parse_socketcand_message(m, &why);
  if (!parsed) throw TransportError(where(o) + ": malformed answer to " + step + ": '" + m + "': " + why);
  if (parsed->kind == SocketcandMessage::Kind::kError)
    throw TransportError(where(o) + ": the server refused " + step + ": " + parsed->text);
  if (parsed->kind != kind) throw TransportError(where(o) + ": unexpected answer to " + step + ": '" + m + "'");
}

}  // namespace

std::unique_ptr<SocketcandTransport> SocketcandTransport::connect(const SocketcandOptions& o) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  const int gai = getaddrinfo(o.host.c_str(), std::to_string(o.port).c_str(), &hints, &res);
  if (gai != 0) throw TransportError(where(o) + ": cannot resolve host '" + o.host + "': " + gai_strerror(gai));
  const std::int64_t deadline = now_us() + static_cast<std::int64_t>(o.connect_timeout_s * 1e6);
  int fd = -1;
  std::string last_error = "timed out";
  int attempts = 0;
  while (fd < 0) {
    for (addrinfo* a = res; a && fd < 0; a = a->ai_next) {
      const int s = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
      if (s < 0) {
        last_error = std::strerror(errno);
        continue;
      }
      ++attempts;
      if (::connect(s, a->ai_addr, a->ai_addrlen) == 0) {
        fd = s;
      } else {
        last_error = std::strerror(errno);
        ::close(s);
      }
    }
    if (fd >= 0) break;
    if (now_us() >= deadline) {
      freeaddrinfo(res);
      throw TransportError(where(o) + ": cannot connect after " + std::to_string(attempts) + " attempts in " +
                           std::to_string(o.connect_timeout_s) + " s: " + last_error + " (is the server running?)");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the server may still be starting
  }
  freeaddrinfo(res);
  const int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);  // one frame a message: no Nagle delay
  std::unique_ptr<SocketcandTransport> t(new SocketcandTransport(fd, o));
  expect(fd, t->framer_, o, SocketcandMessage::Kind::kHi, "the greeting (< hi >)");
  send_all(fd, "< open " + o.bus + " >", o);
  expect(fd, t->framer_, o, SocketcandMessage::Kind::kOk, ("< open " + o.bus + " >").c_str());
  send_all(fd, "< rawmode >", o);
  expect(fd, t->framer_, o, SocketcandMessage::Kind::kOk, "< rawmode >");
  const int flags = fcntl(fd, F_GETFL, 0);
  fcntl(fd, F_SETFL, flags | O_NONBLOCK);
  return t;
}

SocketcandTransport::~SocketcandTransport() {
  if (fd_ >= 0) {
    flush();
    ::close(fd_);
  }
}

std::string SocketcandTransport::describe() const { return where(options_) + " bus " + options_.bus; }

bool SocketcandTransport::flush() {
  std::size_t off = 0;
  while (off < out_len_) {
    const ssize_t w = ::send(fd_, out_.data() + off, out_len_ - off, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (w < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) {
        ++counters_.tx_eagain;
        break;
      }
      lost_ = true;
      ++counters_.tx_failed;
      out_len_ = 0;
      return false;
    }
    off += static_cast<std::size_t>(w);
  }
  if (off > 0) {
    std::memmove(out_.data(), out_.data() + off, out_len_ - off);
    out_len_ -= off;
  }
  return true;
}

bool SocketcandTransport::send(const CanFrame& frame) {
  if (lost_) {
    ++counters_.tx_failed;
    return false;
  }
  char msg[64];
  const std::size_t n = format_socketcand_send(frame, msg);
  if (out_len_ + n > out_.size()) {
    flush();
    if (out_len_ + n > out_.size()) {
      ++counters_.tx_enobufs;  // the TCP peer is not reading: like a full TX queue
      return false;
    }
  }
  std::memcpy(out_.data() + out_len_, msg, n);
  out_len_ += n;
  if (!flush()) return false;
  ++counters_.frames_sent;
  return true;
}

bool SocketcandTransport::lost(std::span<RxFrame> out, std::size_t& n) {
  if (!lost_ || lost_reported_ || n >= out.size()) return false;
  out[n++] = RxFrame{CanFrame{}, true, bus_error::kTransportLost};
  ++counters_.error_events;
  lost_reported_ = true;
  return true;
}

std::size_t SocketcandTransport::receive(std::span<RxFrame> out) {
  std::size_t n = 0;
  while (n < out.size()) {
    if (in_pos_ == in_len_ && !lost_) {
      const ssize_t got = ::recv(fd_, in_.data(), in_.size(), MSG_DONTWAIT);
      if (got == 0) {
        lost_ = true;
      } else if (got < 0) {
        if (errno == EINTR) continue;
        if (errno != EAGAIN && errno != EWOULDBLOCK) lost_ = true;
        if (!lost_) break;
      } else {
        in_pos_ = 0;
        in_len_ = static_cast<std::size_t>(got);
      }
    }
    if (in_pos_ == in_len_) {
      lost(out, n);
      break;
    }
    in_pos_ += framer_.feed(std::string_view(in_.data() + in_pos_, in_len_ - in_pos_));
    const std::string_view m = framer_.message();
    if (m.empty()) continue;
    const auto parsed = parse_socketcand_message(m);
    framer_.clear_message();
    if (!parsed) {
      ++counters_.rx_malformed;
      continue;
    }
    if (parsed->kind == SocketcandMessage::Kind::kFrame && !parsed->is_error_frame) {
      out[n++] = RxFrame{parsed->frame, false, 0};
      ++counters_.frames_received;
    } else if (parsed->kind == SocketcandMessage::Kind::kFrame || parsed->kind == SocketcandMessage::Kind::kError) {
      out[n++] = RxFrame{CanFrame{}, true, parsed->is_error_frame ? parsed->error_classes : bus_error::kTransportLost};
      ++counters_.error_events;
    } else {
      ++counters_.rx_malformed;  // hi/ok/send have no place in raw mode from a server
    }
  }
  counters_.rx_malformed += framer_.oversized() - std::min(framer_.oversized(), counted_oversized_);
  counted_oversized_ = framer_.oversized();
  return n;
}

bool SocketcandTransport::wait_readable(std::int64_t timeout_us) {
  if (in_pos_ < in_len_ || lost_) return true;
  pollfd p{fd_, POLLIN, 0};
  return poll(&p, 1, static_cast<int>(timeout_us / 1000)) > 0;
}

}  // namespace springbok::firmware_app
