// The loop's core over the loopback bus under a fake clock: the run's sequencing, and
// every tier-2 trip (drive silence, reply out of range, error frame, bus-off,
// over-voltage, deadline streak, non-finite command) and the stop request in flight,
// each asserted on the frames actually sent (decoded).
#include <gtest/gtest.h>

#include <cstdio>

#include "fake_drives.hpp"
#include "springbok/firmware_app/supervisor.hpp"

namespace springbok::firmware_app {
namespace {

using testing::is_damping;
using testing::Rig;
using testing::test_config;

// From the latch on, until exit motor mode, every frame to either drive is damping;
// then exactly one exit-motor-mode frame per drive, and nothing after it.
// Prints the frames around the latch as the bus saw them (the test log shows them).
void show(const Rig& rig, std::uint64_t from_tick) {
  const char* names[] = {"hip", "knee"};
  for (const testing::SentFrame& s : rig.drives.sent) {
    if (s.tick + 1 < from_tick || s.tick > from_tick + 1) continue;
    for (int j = 0; j < 2; ++j)
      if (s.frame.id == test_config().drives[j].id) {
        const DriveCommand d = decode_command(s.frame, test_config().drives[j].ranges);
        std::printf("  tick %llu -> %-4s kp %7.2f kd %5.3f tau_ff %8.3f%s\n", static_cast<unsigned long long>(s.tick), names[j],
                    d.kp_nm_per_rad, d.kd_nm_s_per_rad, d.torque_ff_nm, is_damping(s.frame, j) ? "  (damping)" : "");
      }
  }
  const auto last = rig.drives.to(0);
  std::printf("  ... %zu frames to the hip in all, the last: %s\n", last.size(),
              as_special(last.back()) == SpecialCommand::kExitMotorMode ? "EXIT-MOTOR-MODE" : "a command");
}

void expect_damped_then_exit(const Rig& rig, std::uint64_t from_tick) {
  show(rig, from_tick);
  for (int j = 0; j < 2; ++j) {
    const auto frames = rig.drives.to(j, from_tick);
    ASSERT_GE(frames.size(), 2u) << "joint " << j;
    for (std::size_t i = 0; i + 1 < frames.size(); ++i) EXPECT_TRUE(is_damping(frames[i], j)) << "joint " << j << " frame " << i;
    const auto last = as_special(frames.back());
    ASSERT_TRUE(last) << "joint " << j;
    EXPECT_EQ(*last, SpecialCommand::kExitMotorMode);
  }
}

TEST(Controller, JumpsThenStopsAndExitsMotorModeWithoutDamping) {
  Rig rig(2);
  rig.run(20000);
  ASSERT_TRUE(rig.ctrl.done());
  EXPECT_EQ(rig.ctrl.exit_code(), exit_code::kOk);
  EXPECT_EQ(rig.ctrl.last_outputs().jumps_completed, 2u);
  EXPECT_FALSE(rig.ctrl.supervisor().latched());
  EXPECT_EQ(rig.ctrl.stats().damping_frames, 0u);
  EXPECT_EQ(rig.ctrl.stats().late_replies, 0u);  // the fake drives answer within the tick
  for (int j = 0; j < 2; ++j) {
    const auto frames = rig.drives.to(j);
    ASSERT_TRUE(as_special(frames.back()));
    EXPECT_EQ(*as_special(frames.back()), SpecialCommand::kExitMotorMode);
    // Until then the executive's commands went out as they were (Kp 40 in Stance):
    // its stop reached Passive, so the run left motor mode without the damped state.
    const DriveCommand c = decode_command(frames[frames.size() - 2], test_config().drives[j].ranges);
    const ValueRange& kp = test_config().drives[j].ranges.kp_nm_per_rad;
    EXPECT_NEAR(c.kp_nm_per_rad, 40.0, (kp.max - kp.min) / 4095);  // one 12-bit wire step
    EXPECT_FALSE(is_damping(frames[frames.size() - 2], j));
  }
  // The inputs carried the replies: fresh every tick, the drive's position, i_q from
  // the reported torque (Kt i_q / eta), the reported bus voltage.
  const fsm::Inputs& in = rig.exec.seen[100];
  EXPECT_TRUE(in.joints[0].fresh && in.joints[1].fresh);
  EXPECT_NEAR(in.joints[0].position_rad, 0.1, 25.0 / 65535);
  EXPECT_NEAR(in.bus_voltage_v, 50.0, 0.25);
  EXPECT_DOUBLE_EQ(in.time_s, 100 * 0.001);
}

TEST(Controller, DriveSilentFor20MsLatchesDamping) {
  Rig rig;
  rig.run(50);
  ASSERT_EQ(rig.exec.phase(), fsm::Phase::kStance);
  const std::uint64_t silent_from = rig.ctrl.tick_index();
  rig.drives.drive[1].silent = true;
  while (!rig.ctrl.supervisor().latched() && rig.ctrl.tick_index() < silent_from + 100) rig.tick();
  ASSERT_TRUE(rig.ctrl.supervisor().latched());
  EXPECT_EQ(rig.ctrl.supervisor().first_trip(), trip::kDriveSilent);
  EXPECT_EQ(rig.ctrl.supervisor().tripped_joint(), 1);
  // Its last reply was read at tick silent_from; 20 ticks of 1 ms later it trips.
  EXPECT_EQ(rig.ctrl.supervisor().latch_tick(), silent_from + 20);
  const std::uint64_t latch = rig.ctrl.supervisor().latch_tick();
  rig.run(10000);  // the silent knee is never "at rest": leaves after the shutdown timeout
  ASSERT_TRUE(rig.ctrl.done());
  EXPECT_EQ(rig.ctrl.exit_code(), exit_code::kSupervisorFault);
  expect_damped_then_exit(rig, latch);
  EXPECT_GE(rig.ctrl.stats().damping_frames, 2u * 3000);  // 3 s shutdown timeout at 1 kHz, both drives
}

TEST(Controller, OverVoltageDuringRegenerationLatchesDamping) {
  Rig rig(1);
  rig.run_until(fsm::Phase::kBraking);
  rig.drives.drive[0].bus_voltage_v = 57.9;  // below 58 V: nothing
  rig.run(5);
  EXPECT_FALSE(rig.ctrl.supervisor().latched());
  rig.drives.drive[0].bus_voltage_v = 58.6;  // regeneration pumps the bus
  const std::uint64_t at = rig.ctrl.tick_index();
  rig.run(3);
  ASSERT_TRUE(rig.ctrl.supervisor().latched());
  EXPECT_EQ(rig.ctrl.supervisor().first_trip(), trip::kOverVoltage);
  EXPECT_EQ(rig.ctrl.supervisor().latch_tick(), at + 1);  // the reply is read at the next tick
  rig.drives.drive[0].bus_voltage_v = 50;
  rig.run(10000);
  ASSERT_TRUE(rig.ctrl.done());
  EXPECT_EQ(rig.ctrl.exit_code(), exit_code::kSupervisorFault);
  expect_damped_then_exit(rig, rig.ctrl.supervisor().latch_tick());
}

TEST(Controller, BusOffLatchesDamping) {
  Rig rig(1);
  rig.run_until(fsm::Phase::kFlight);
  rig.bus.inject_error(bus_error::kBusOff);
  const std::uint64_t at = rig.ctrl.tick_index();
  rig.tick();
  ASSERT_TRUE(rig.ctrl.supervisor().latched());
  EXPECT_EQ(rig.ctrl.supervisor().first_trip(), trip::kBusOff);
  EXPECT_EQ(rig.ctrl.supervisor().latch_tick(), at);
  rig.run(10000);
  EXPECT_EQ(rig.ctrl.exit_code(), exit_code::kSupervisorFault);
  expect_damped_then_exit(rig, at);
}

TEST(Controller, ErrorFrameLatchesDamping) {
  Rig rig;
  rig.run(30);
  rig.bus.inject_error(bus_error::kController | bus_error::kNoAck);
  const std::uint64_t at = rig.ctrl.tick_index();
  rig.tick();
  ASSERT_TRUE(rig.ctrl.supervisor().latched());
  EXPECT_EQ(rig.ctrl.supervisor().first_trip(), trip::kBusError);
  rig.run(10000);
  expect_damped_then_exit(rig, at);
}

TEST(Controller, ReplyOutOfRangeLatchesDamping) {
  for (int which = 0; which < 2; ++which) {
    Rig rig;
    rig.run(30);
    if (which == 0)
      rig.drives.drive[0].position_rad = 2.7;  // beyond 2.4 rad + 0.2 rad margin
    else
      rig.drives.drive[1].velocity_rad_per_s = -31;  // beyond 30 rad/s
    const std::uint64_t at = rig.ctrl.tick_index();
    rig.run(2);
    ASSERT_TRUE(rig.ctrl.supervisor().latched()) << which;
    EXPECT_EQ(rig.ctrl.supervisor().first_trip(), trip::kReplyOutOfRange);
    EXPECT_EQ(rig.ctrl.supervisor().tripped_joint(), which);
    EXPECT_EQ(rig.ctrl.supervisor().latch_tick(), at + 1);
    rig.drives.drive[0].position_rad = 0.1;
    rig.drives.drive[1].velocity_rad_per_s = 0;
    rig.run(10000);
    expect_damped_then_exit(rig, at + 1);
  }
}

TEST(Controller, MissedDeadlineStreakLatchesDamping) {
  Rig rig;
  rig.run(30);
  const std::int64_t late = 600000;  // 0.6 ms > deadline_late_s = 0.5 ms
  for (int i = 0; i < test_config().supervisor.deadline_miss_streak - 1; ++i) rig.tick(late);
  rig.tick(0);  // the streak is broken
  EXPECT_FALSE(rig.ctrl.supervisor().latched());
  for (int i = 0; i < test_config().supervisor.deadline_miss_streak; ++i) rig.tick(late);
  ASSERT_TRUE(rig.ctrl.supervisor().latched());
  EXPECT_EQ(rig.ctrl.supervisor().first_trip(), trip::kDeadlineStreak);
  EXPECT_EQ(rig.ctrl.stats().overruns, 2u * test_config().supervisor.deadline_miss_streak - 1);
  const std::uint64_t at = rig.ctrl.supervisor().latch_tick();
  rig.run(10000);
  expect_damped_then_exit(rig, at);
}

TEST(Controller, NonFiniteCommandIsNeverSentAndLatchesDamping) {
  Rig rig(1);
  rig.exec.nan_at_tick = 180;  // mid-thrust
  rig.run(200);
  ASSERT_TRUE(rig.ctrl.supervisor().latched());
  EXPECT_EQ(rig.ctrl.supervisor().first_trip(), trip::kNonFiniteCommand);
  EXPECT_EQ(rig.ctrl.supervisor().latch_tick(), 180u);
  rig.run(10000);
  expect_damped_then_exit(rig, 180);  // tick 180's own frames are already damping
}

// SIGTERM in flight is the executive's controlled stop: the stop request goes to it every
// tick from then on; its own commands keep going out (no damping frame: the flight lands
// and brakes as planned, then the stance honours the stop), and once it is Passive the
// run leaves motor mode, exit code 0.
TEST(Controller, StopRequestInFlightIsTheExecutivesControlledStop) {
  Rig rig(3);
  rig.run_until(fsm::Phase::kFlight);
  rig.run(20);
  ASSERT_EQ(rig.exec.phase(), fsm::Phase::kFlight);
  const std::uint32_t jumps = rig.ctrl.last_outputs().jumps_completed;
  rig.ctrl.request_stop();
  const std::uint64_t at = rig.ctrl.tick_index();
  rig.run(10000);
  ASSERT_TRUE(rig.ctrl.done());
  EXPECT_EQ(rig.ctrl.exit_code(), exit_code::kOk);
  EXPECT_FALSE(rig.ctrl.supervisor().latched());
  EXPECT_EQ(rig.ctrl.stats().damping_frames, 0u);
  EXPECT_EQ(rig.ctrl.last_outputs().jumps_completed, jumps + 1) << "the flight's jump was finished, no other begun";
  for (std::size_t k = at; k < rig.exec.seen.size(); ++k)
    ASSERT_EQ(rig.exec.seen[k].request, fsm::Request::kStop) << "tick " << k;
  for (int j = 0; j < 2; ++j) {
    const auto frames = rig.drives.to(j, at);
    ASSERT_GE(frames.size(), 2u);
    for (std::size_t i = 0; i + 1 < frames.size(); ++i) ASSERT_FALSE(is_damping(frames[i], j)) << "joint " << j << " frame " << i;
    ASSERT_TRUE(as_special(frames.back()));
    EXPECT_EQ(*as_special(frames.back()), SpecialCommand::kExitMotorMode);
  }
}

// An executive that never reaches Passive after the stop (here: a stance that ignores
// it) is taken over by the damped state stop_timeout_s after the request; exit code 0.
TEST(Controller, AStopTheExecutiveDoesNotFinishEndsDampedAfterTheTimeout) {
  FirmwareConfig cfg = test_config();
  cfg.supervisor.stop_timeout_s = 0.5;
  LoopbackTransport bus{4096};
  testing::FakeDrives drives{bus};
  testing::ScriptedExecutive exec;
  exec.ignore_stop = true;
  Controller ctrl(cfg, testing::test_model(), bus, exec, 0, nullptr);
  std::uint64_t k = 0;
  for (; k < 300; ++k) {
    ctrl.tick(TickTime{static_cast<std::int64_t>(k) * 1000000, 0, 0});
    drives.service(k);
  }
  ctrl.request_stop();
  const std::uint64_t at = k;
  for (; k < 20000 && !ctrl.done(); ++k) {
    ctrl.tick(TickTime{static_cast<std::int64_t>(k) * 1000000, 0, 0});
    drives.service(k);
  }
  ASSERT_TRUE(ctrl.done());
  EXPECT_EQ(ctrl.exit_code(), exit_code::kOk);
  const auto frames = drives.to(1, at);
  std::size_t first_damped = 0;
  while (first_damped < frames.size() && !is_damping(frames[first_damped], 1)) ++first_damped;
  // Commanded by the executive for the timeout (500 ticks, +-1 for where the check
  // falls in the tick), then damped.
  EXPECT_NEAR(static_cast<double>(first_damped), 500.0, 1.5);
  EXPECT_GT(ctrl.stats().damping_frames, 0u);
}

// An executive Fault is tier 1's own latched damped state: its commands keep going out
// (the supervisor does not override what it did not trip on) until the joints rest,
// then exit motor mode, exit code 4. A supervisor trip on top takes over the drives.
TEST(Controller, ExecutiveFaultKeepsItsOwnDampingThenExitsWithItsCode) {
  for (bool then_bus_off : {false, true}) {
    struct Faulting final : TickStepper {
      fsm::Outputs out;
      const fsm::Outputs& step(const fsm::Inputs&) override {
        out.phase = fsm::Phase::kFault;
        out.fault = fsm::FaultCode::kDriveStale;
        for (auto& j : out.joints) j = fsm::JointCommand{0.1, 0, 0, 5.0, 0};  // its fault damping, Kd 5
        return out;
      }
    } exec;
    LoopbackTransport bus;
    testing::FakeDrives drives(bus);
    Controller ctrl(test_config(), testing::test_model(), bus, exec, 0, nullptr);
    for (int k = 0; k < 10000 && !ctrl.done(); ++k) {
      if (then_bus_off && k == 100) bus.inject_error(bus_error::kBusOff);
      ctrl.tick(TickTime{k * 1000000LL, 0, 0});
      drives.service(static_cast<std::uint64_t>(k));
    }
    ASSERT_TRUE(ctrl.done());
    EXPECT_EQ(ctrl.exit_code(), exit_code::kExecutiveFault);  // the first cause
    const auto frames = drives.to(1);
    const DriveCommand early = decode_command(frames[50], test_config().drives[1].ranges);
    EXPECT_NEAR(early.kd_nm_s_per_rad, 5.0, 5.0 / 4095);
    EXPECT_FALSE(is_damping(frames[50], 1));
    EXPECT_EQ(is_damping(frames[frames.size() - 2], 1), then_bus_off);
    EXPECT_EQ(ctrl.stats().damping_frames > 0, then_bus_off);
  }
}

// Lock-step (a simulated bus): every tick waits for the replies, which arrive during
// the wait; a drive that falls silent is waited for once, then its silence is counted
// in ticks as on the clock.
TEST(Controller, LockstepWaitsForRepliesAndASilentDriveOnlyOnce) {
  Rig rig;
  int polls = 0;
  rig.bus.set_peer([&] {
    ++polls;
    rig.drives.service(rig.ctrl.tick_index());
  });
  rig.ctrl.set_lockstep_reply_wait(2000000);  // 2 s in 1 ms polls
  auto step = [&] { rig.ctrl.tick(TickTime{static_cast<std::int64_t>(rig.ctrl.tick_index()) * 1000000, 0, 0}); };
  for (int i = 0; i < 50; ++i) step();
  EXPECT_EQ(rig.ctrl.stats().late_replies, 0u);
  EXPECT_TRUE(rig.ctrl.last_inputs().joints[0].fresh && rig.ctrl.last_inputs().joints[1].fresh);
  rig.drives.drive[1].silent = true;
  const std::uint64_t from = rig.ctrl.tick_index();
  polls = 0;
  step();  // waits the whole budget for the knee once
  EXPECT_GE(polls, 2000);
  polls = 0;
  while (!rig.ctrl.supervisor().latched() && rig.ctrl.tick_index() < from + 100) step();
  EXPECT_LE(polls, 40);  // about one poll a tick: the silent knee is not waited for again
  EXPECT_EQ(rig.ctrl.supervisor().first_trip(), trip::kDriveSilent);
  // In lock-step the replies to tick k-1's commands are read in tick k's wait: the
  // last knee reply was read at tick from - 1; 20 ticks later it trips.
  EXPECT_EQ(rig.ctrl.supervisor().latch_tick(), from - 1 + 20);
}

TEST(Supervisor, DescribesItsTrips) {
  char buf[160];
  EXPECT_STREQ(describe_trips(trip::kDriveSilent | trip::kBusOff, buf), "drive-silent|bus-off");
  EXPECT_STREQ(describe_trips(0, buf), "none");
}

TEST(Histogram, QuantilesOfKnownLateness) {
  LatenessHistogram h;
  for (int i = 0; i < 1000; ++i) h.add(i * 1000);  // 0..999 us
  EXPECT_DOUBLE_EQ(h.quantile_us(0.5), 500);
  EXPECT_DOUBLE_EQ(h.quantile_us(0.99), 990);
  EXPECT_EQ(h.max_ns(), 999000);
  h.add(1000000000);  // beyond the last bin: counted in the overflow bin
  EXPECT_DOUBLE_EQ(h.quantile_us(1.0), LatenessHistogram::kBins + 1.0);
}

}  // namespace
}  // namespace springbok::firmware_app
