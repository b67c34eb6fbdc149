// Events: each located where its root function vanishes, and handled as documented.
#include <cmath>

#include <gtest/gtest.h>

#include "sim_test_util.hpp"

namespace springbok {
namespace {

using simtest::sim_config;

// CVODE's root finder stops within ~100 ulp of the crossing time; the state error
// there is the integration error (1e-10 relative): hence the 1e-8 on positions.
constexpr double kEventTol = 1e-8;

TEST(Events, JointEndStopIsCountedAtTheLimit) {
  sim::LegSimulator simulator(simtest::leg(), sim_config());
  sim::LegState s0;
  s0.q = model::Vec3(3.0, 1.5, 0.0);
  sim::TorqueScheduleController ctrl([](double) { return std::array<double, 2>{60.0, 0.0}; });
  const sim::RunResult r = simulator.run(s0, ctrl, 0.4, {.stop_when_settled = false});
  ASSERT_GE(r.end_stop_hits, 1);
  const sim::Event* e = r.first(sim::EventKind::kEndStop);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->joint, 0);
  EXPECT_NEAR(e->q[1], simtest::leg().joints[0].position_max_rad, kEventTol);
  EXPECT_EQ(r.termination, sim::Termination::kDuration);
}

TEST(Events, KneeOnTheGroundEndsTheRun) {
  sim::LegSimulator simulator(simtest::leg(), sim_config());
  sim::DropSpec spec = simtest::must_show_drop();
  spec.q_landing_rad = {0.4, -0.4};  // n.5: the knee bends backwards and folds under the load
  spec.kp_nm_per_rad = {150, 150};
  spec.kd_nm_s_per_rad = {8, 8};
  const sim::RunResult r = sim::run_drop(simulator, spec);
  ASSERT_EQ(r.termination, sim::Termination::kKneeGround);
  model::Kinematics k;
  model::forward_kinematics<double>(simulator.model(), r.final_state.q, r.final_state.v, k);
  EXPECT_NEAR(k.knee.y(), 0.0, kEventTol);
  EXPECT_EQ(r.events.back().kind, sim::EventKind::kKneeGround);
}

TEST(Events, GuideLowerEndEndsTheRun) {
  sim::SimConfig cfg = sim_config();
  cfg.guide_lower_end_hip_height_m = 0.695;
  sim::LegSimulator simulator(simtest::leg(), cfg);
  const sim::RunResult r = sim::run_drop(simulator, simtest::must_show_drop());
  ASSERT_EQ(r.termination, sim::Termination::kGuideEnd);
  EXPECT_NEAR(r.final_state.q[0], 0.695, kEventTol);
}

/// Lands softly, then at t = 0.6 s straightens the leg hard: the leg pushes off,
/// the normal force falls to zero (lift-off), it flies and lands again.
class PushOff final : public sim::Controller {
 public:
  sim::JointCommands step(const sim::SensorReadings& r) override {
    sim::JointCommands c{};
    const bool push = r.time_s >= 0.6;
    for (int j = 0; j < 2; ++j) {
      c[j].position_rad = push ? 0.0 : 0.8;
      c[j].kp_nm_per_rad = push ? 400.0 : 150.0;
      c[j].kd_nm_s_per_rad = push ? 4.0 : 8.0;
    }
    return c;
  }
};

TEST(Events, LiftoffWhenTheNormalForceVanishesThenLandsAgain) {
  sim::LegSimulator simulator(simtest::leg(), sim_config());
  sim::DropSpec spec = simtest::must_show_drop();
  spec.q_landing_rad = {0.8, 0.8};
  PushOff ctrl;
  const sim::RunResult r = simulator.run(sim::drop_initial_state(simulator.model(), spec), ctrl, 1.5, {.stop_when_settled = false});
  int liftoff = -1;
  for (std::size_t i = 0; i < r.events.size(); ++i)
    if (r.events[i].kind == sim::EventKind::kLiftoff && liftoff < 0) liftoff = static_cast<int>(i);
  ASSERT_GE(liftoff, 0) << "no lift-off";
  EXPECT_GT(r.events[liftoff].time_s, 0.6);
  // The log row just before the lift-off carries the stance force at the event.
  for (const sim::LogRow& w : r.log) {
    if (w.event == liftoff) {
      EXPECT_NEAR(w.contact_force_n.y(), 0.0, 1e-6);
      break;
    }
  }
  bool landed_again = false;
  for (std::size_t i = liftoff; i < r.events.size(); ++i) landed_again |= r.events[i].kind == sim::EventKind::kTouchdown;
  EXPECT_TRUE(landed_again);
}

}  // namespace
}  // namespace springbok
