// The loop's core allocates nothing once constructed: a two-jump run through
// Controller::tick over the loopback bus, with the log rings, under the counting
// allocator of tests/support (counting only on this thread: the log writer's thread
// formats strings, as it may).
#include <cstdio>
#include <unistd.h>

#include <gtest/gtest.h>

#include "counting_allocator.hpp"
#include "fake_drives.hpp"

namespace springbok::firmware_app {
namespace {

// The scripted executive without its input record (which allocates by design).
struct Quiet final : TickStepper {
  testing::ScriptedExecutive inner;
  fsm::Outputs out;
  const fsm::Outputs& step(const fsm::Inputs& in) override {
    out = inner.step(in);
    inner.seen.clear();  // capacity kept: no allocation after the first tick
    return out;
  }
};

TEST(Allocation, TheLoopCoreAllocatesNothingPerTick) {
  char tmpl[] = "/tmp/springbok_fw_alloc_XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  LogWriter log(run_log_paths(dir, "alloc"), "can0", {});
  LoopbackTransport bus(4096);
  testing::FakeDrives drives(bus);
  drives.sent.reserve(100000);
  Quiet exec;
  exec.inner.seen.reserve(1);
  Controller ctrl(testing::test_config(), testing::test_model(), bus, exec, 2, &log);
  long during_ticks = 0;
  for (std::uint64_t k = 0; k < 20000 && !ctrl.done(); ++k) {
    springbok::testing::reset_allocations();
    springbok::testing::count_allocations(true);
    ctrl.tick(TickTime{static_cast<std::int64_t>(k) * 1000000, 0, 0});
    springbok::testing::count_allocations(false);
    during_ticks += springbok::testing::allocations();
    drives.service(k);  // the fake drives (take_sent returns a vector) are not the loop
  }
  ASSERT_TRUE(ctrl.done());
  EXPECT_EQ(ctrl.last_outputs().jumps_completed, 2u);
  EXPECT_EQ(during_ticks, 0);
  log.close();
  EXPECT_EQ(log.dropped(), 0u);
  std::remove(log.paths().csv.c_str());
  std::remove(log.paths().candump.c_str());
  rmdir(dir.c_str());
}

}  // namespace
}  // namespace springbok::firmware_app
