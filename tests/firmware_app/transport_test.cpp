// The transports: socketcand's message codec and framer, the client against a small
// socketcand server in a thread (handshake, frames both ways, errors, a server that
// starts late, one that never does), SocketCAN where the kernel has AF_CAN (skipped
// with its reason here) with its twin over the loopback bus, and the loopback itself.

#include <string>

#include <gtest/gtest.h>

#include "springbok/firmware_app/loopback_transport.hpp"
#include "springbok/firmware_app/mit_codec.hpp"
#include "springbok/firmware_app/socketcan_transport.hpp"
#include "springbok/firmware_app/socketcand.hpp"
#include "socketcand_server.hpp"

namespace springbok::firmware_app {
namespace {

TEST(Socketcand, ParsesEveryServerAndClientMessage) {
  auto m = parse_socketcand_message("< hi >");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, SocketcandMessage::Kind::kHi);
  m = parse_socketcand_message("  < ok >\n");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, SocketcandMessage::Kind::kOk);
  m = parse_socketcand_message("< open can0 >");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->text, "can0");
  m = parse_socketcand_message("< frame 0 1699999999.123456 01800080FF07 >");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, SocketcandMessage::Kind::kFrame);
  EXPECT_EQ(m->timestamp_us, 1699999999123456);
  EXPECT_EQ(m->frame, (CanFrame{0, 6, {0x01, 0x80, 0x00, 0x80, 0xFF, 0x07, 0, 0}}));
  m = parse_socketcand_message("< frame 123 1.000000  >");  // no data
  ASSERT_TRUE(m);
  EXPECT_EQ(m->frame.dlc, 0);
  m = parse_socketcand_message("< frame 20000040 1.000000 0000000000000000 >");
  ASSERT_TRUE(m);
  EXPECT_TRUE(m->is_error_frame);
  EXPECT_EQ(m->error_classes, bus_error::kBusOff);
  m = parse_socketcand_message("< error could not open bus can7 >");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, SocketcandMessage::Kind::kError);
  EXPECT_EQ(m->text, "could not open bus can7");
  // Our own send line parses back to the frame.
  const CanFrame f{0x2, 8, {0x7F, 0xFF, 0x80, 0x00, 0x00, 0x99, 0x97, 0xFF}};
  char line[64];
  format_socketcand_send(f, line);
  EXPECT_STREQ(line, "< send 2 8 7F FF 80 00 00 99 97 FF >");
  m = parse_socketcand_message(line);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, SocketcandMessage::Kind::kSend);
  EXPECT_EQ(m->frame, f);
  const auto back = parse_socketcand_message(format_socketcand_frame(f, 42));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->frame, f);
  EXPECT_EQ(back->timestamp_us, 42);
}

TEST(Socketcand, MalformedMessagesAreRefusedWithAReason) {
  for (const char* bad : {"", "hi", "< hi", "hi >", "<>", "< >", "< hello >", "< hi there >", "< open >", "< open a b >",
                          "< send 1 9 00 00 00 00 00 00 00 00 00 >", "< send 1 2 00 >", "< send 1 1 000 >", "< send 1 1 GG >",
                          "< send 800 0 >", "< send 20000000 0 >", "< frame 1 1.23 00 >", "< frame 1 x.000000 00 >",
                          "< frame 1 1.000000 0 >", "< frame 1 1.000000 000102030405060708 >", "< frame 1FFFFFFFF 1.000000 00 >",
                          "< frame 1 1.000000 00 extra >", "< ok < hi > >", "< frame 1 12345678901.000000 00 >"}) {
    std::string why;
    EXPECT_FALSE(parse_socketcand_message(bad, &why)) << bad;
    EXPECT_FALSE(why.empty()) << bad;
  }
}

TEST(Socketcand, FramerSplitsAStreamAndDropsOversizedMessages) {
  SocketcandFramer f;
  const std::string stream = "< hi >< ok >  junk < frame 1 1.000000 00 >< " + std::string(200, 'x') + " >< ok >";
  std::vector<std::string> got;
  std::string_view rest = stream;
  while (!rest.empty()) {
    rest.remove_prefix(f.feed(rest));
    if (!f.message().empty()) {
      got.emplace_back(f.message());
      f.clear_message();
    }
  }
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0], "< hi >");
  EXPECT_EQ(got[2], "< frame 1 1.000000 00 >");
  EXPECT_EQ(got[3], "< ok >");
  EXPECT_EQ(f.oversized(), 1u);
}

// The support server answering every `< send >` with a drive-style reply frame; it can
// push an error frame.
class TinyServer {
 public:
  explicit TinyServer(int port = 0, std::string open_answer = "< ok >", int delay_ms = 0)
      : server_({port, std::move(open_answer), delay_ms}, [this](const CanFrame& f, const auto& reply) {
          ++sends;
          const DriveReply r{static_cast<std::uint8_t>(f.id), 0.25, -1.5, 3.0};
          reply(format_socketcand_frame(encode_reply(r.drive_id, r, DriveRanges{}), 1000000 + sends));
        }) {}
  int port() const { return server_.port(); }
  void push_bus_off() { server_.push("< frame 20000040 1.000000 0000000000000000 >"); }
  std::atomic<int> sends{0};  // before server_: its thread may count at once

 private:
  springbok::testing::SocketcandServer server_;
};

std::size_t receive_some(Transport& t, std::vector<RxFrame>& out, std::size_t want) {
  std::array<RxFrame, 16> buf;
  for (int i = 0; i < 400 && out.size() < want; ++i) {  // up to 2 s on a loaded machine
    t.wait_readable(5000);
    const std::size_t n = t.receive(buf);
    out.insert(out.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
  }
  return out.size();
}

TEST(SocketcandClient, HandshakeThenFramesBothWaysAndErrorFrames) {
  TinyServer server;
  SocketcandOptions o;
  o.port = server.port();
  auto t = SocketcandTransport::connect(o);
  EXPECT_EQ(t->describe(), "socketcand 127.0.0.1:" + std::to_string(server.port()) + " bus can0");
  for (std::uint32_t id : {1u, 2u}) EXPECT_TRUE(t->send(encode_command(id, DriveCommand{0.5, 0, 10, 1, 0}, DriveRanges{})));
  std::vector<RxFrame> got;
  ASSERT_EQ(receive_some(*t, got, 2), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_FALSE(got[i].is_error);
    const auto r = decode_reply(got[i].frame, DriveRanges{});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->drive_id, i + 1);
    EXPECT_NEAR(r->position_rad, 0.25, 25.0 / 65535);
  }
  server.push_bus_off();
  got.clear();
  ASSERT_EQ(receive_some(*t, got, 1), 1u);
  EXPECT_TRUE(got[0].is_error);
  EXPECT_EQ(got[0].error_classes, bus_error::kBusOff);
  EXPECT_EQ(t->counters().frames_sent, 2u);
  EXPECT_EQ(t->counters().frames_received, 2u);
  EXPECT_EQ(t->counters().error_events, 1u);
}

TEST(SocketcandClient, RetriesUntilALateServerListens) {
  // Reserve a free port, release it, and let the server take it 300 ms after the
  // client began connecting.
  int port = 0;
  {
    TinyServer probe;
    port = probe.port();
  }
  TinyServer late(port, "< ok >", 300);
  SocketcandOptions o;
  o.port = port;
  o.connect_timeout_s = 20;
  auto t = SocketcandTransport::connect(o);
  EXPECT_TRUE(t->send(encode_command(1, DriveCommand{}, DriveRanges{})));
}

TEST(SocketcandClient, NoServerIsAClearErrorAfterTheTimeout) {
  int port = 0;
  {
    TinyServer probe;
    port = probe.port();
  }
  SocketcandOptions o;
  o.port = port;
  o.connect_timeout_s = 0.2;
  try {
    SocketcandTransport::connect(o);
    FAIL();
  } catch (const TransportError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("socketcand 127.0.0.1:" + std::to_string(port) + ": cannot connect"), std::string::npos) << m;
    EXPECT_NE(m.find("is the server running?"), std::string::npos) << m;
  }
}

TEST(SocketcandClient, ARefusedOpenNamesTheServersReason) {
  TinyServer server(0, "< error no such bus can0 >");
  SocketcandOptions o;
  o.port = server.port();
  try {
    SocketcandTransport::connect(o);
    FAIL();
  } catch (const TransportError& e) {
    EXPECT_NE(std::string(e.what()).find("refused < open can0 >: no such bus can0"), std::string::npos) << e.what();
  }
}

TEST(SocketcandClient, AClosedConnectionBecomesOneTransportLostEvent) {
  std::unique_ptr<SocketcandTransport> t;
  {
    TinyServer server;
    SocketcandOptions o;
    o.port = server.port();
    t = SocketcandTransport::connect(o);
  }  // the server closes
  std::vector<RxFrame> got;
  ASSERT_EQ(receive_some(*t, got, 1), 1u);
  EXPECT_TRUE(got[0].is_error);
  EXPECT_EQ(got[0].error_classes, bus_error::kTransportLost);
  got.clear();
  receive_some(*t, got, 1);
  EXPECT_TRUE(got.empty());  // reported once
}

// SocketCAN needs a kernel with AF_CAN and a CAN interface; neither exists on the
// development machines (protocols.md). Its twin below runs the same exchange over the
// loopback bus.
TEST(SocketCan, OpensTheInterfaceWithFiltersAndTimestamps) {
  std::string why;
  if (!af_can_available(&why)) GTEST_SKIP() << why;
  SocketCanOptions o;
  o.interface = "can0";
  o.receive_ids = {0};
  try {
    auto t = SocketCanTransport::open(o);
    EXPECT_EQ(t->describe(), "socketcan can0");
  } catch (const TransportError& e) {
    GTEST_SKIP() << "AF_CAN present but no usable can0: " << e.what();
  }
}

TEST(SocketCan, WithoutAfCanOpenSaysSoAndNamesTheAlternative) {
  std::string why;
  if (af_can_available(&why)) GTEST_SKIP() << "this kernel has AF_CAN: the refusal path cannot be shown here";
  try {
    SocketCanTransport::open(SocketCanOptions{});
    FAIL();
  } catch (const TransportError& e) {
    EXPECT_NE(std::string(e.what()).find("this kernel has no AF_CAN"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("socketcand"), std::string::npos) << e.what();
  }
}

TEST(Loopback, TwinOfSocketCanExchangeWithCountedFullQueue) {
  LoopbackTransport bus(4);
  for (std::uint32_t id : {1u, 2u}) EXPECT_TRUE(bus.send(encode_command(id, DriveCommand{}, DriveRanges{})));
  bus.fail_next_sends(1);
  EXPECT_FALSE(bus.send(encode_command(1, DriveCommand{}, DriveRanges{})));
  EXPECT_EQ(bus.counters().tx_enobufs, 1u);
  const auto sent = bus.take_sent();
  ASSERT_EQ(sent.size(), 2u);
  for (const CanFrame& f : sent) bus.inject_frame(encode_reply(static_cast<std::uint8_t>(f.id), DriveReply{}, DriveRanges{}));
  bus.inject_error(bus_error::kBusOff);
  std::array<RxFrame, 8> rx;
  ASSERT_EQ(bus.receive(rx), 3u);
  EXPECT_EQ(rx[0].frame.data[0], 1);
  EXPECT_TRUE(rx[2].is_error);
  EXPECT_EQ(bus.counters().frames_received, 2u);
  EXPECT_EQ(bus.counters().error_events, 1u);
  for (int i = 0; i < 5; ++i) bus.send(CanFrame{});
  EXPECT_EQ(bus.counters().tx_enobufs, 2u);  // capacity 4: the fifth is refused
}

}  // namespace
}  // namespace springbok::firmware_app
