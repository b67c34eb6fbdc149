// The simulator features the cyclic runs and the friction calibration need: a ground
// at another height, missed drive replies, the base clamped on the guide, and the
// controller ending a run.
#include <cmath>

#include <gtest/gtest.h>

#include "sim_test_util.hpp"
#include "springbok/sim/excite.hpp"
#include "springbok/sim/sensors.hpp"

namespace springbok {
namespace {

// A drop onto a floor 3 cm higher touches down where the closed form for the 3 cm
// shorter fall says (the event is root-found: ~1e-14 s, as on the nominal floor).
TEST(SimGround, RaisedFloorShortensTheFall) {
  sim::SimConfig c = simtest::sim_config();
  c.ground_height_m = 0.03;
  sim::LegSimulator simulator(simtest::leg(), c);
  sim::DropSpec spec = simtest::must_show_drop();
  spec.duration_s = 0.6;
  const sim::RunResult r = sim::run_drop(simulator, spec);
  const sim::Event* td = r.first(sim::EventKind::kTouchdown);
  ASSERT_NE(td, nullptr);
  EXPECT_NEAR(td->time_s, std::sqrt(2.0 * (spec.height_m - 0.03) / 9.81), 1e-9);
  // The stance holds the tip on that floor (projection tolerance 1e-9 m).
  const sim::LogRow& last = r.log.back();
  EXPECT_NEAR(last.tip_m.y(), 0.03, 1e-8);
}

// Missed replies: about p of the joint readings, never the first; a missed one holds
// the previous reading exactly; the noise stream is the same whatever p is.
TEST(SimSensors, MissedRepliesHoldThePreviousReading) {
  sim::SensorConfig c = simtest::sim_config().sensors;
  sim::SensorConfig lossy = c;
  lossy.missed_reply_probability = 0.1;
  sim::SensorModel clean(c, 1e-3), drops(lossy, 1e-3);
  clean.reset({0.1, 0.2});
  drops.reset({0.1, 0.2});
  const int n = 20000;
  int missed = 0;
  sim::SensorReadings prev;
  for (int k = 0; k < n; ++k) {
    const double t = k * 1e-3;
    const std::array<double, 2> q{0.1 + std::sin(t), 0.2 + 0.5 * std::cos(3 * t)}, iq{std::sin(5 * t), 2.0};
    const sim::SensorReadings a = clean.read(t, q, iq, 50.0), b = drops.read(t, q, iq, 50.0);
    for (int j = 0; j < 2; ++j) {
      EXPECT_TRUE(a.fresh[j]);
      if (k == 0) {
        EXPECT_TRUE(b.fresh[j]);
      }
      if (b.fresh[j]) {
        EXPECT_EQ(a.position_rad[j], b.position_rad[j]);  // same noise stream
        EXPECT_EQ(a.current_a[j], b.current_a[j]);
      } else {
        ++missed;
        EXPECT_EQ(b.position_rad[j], prev.position_rad[j]);
        EXPECT_EQ(b.velocity_rad_per_s[j], prev.velocity_rad_per_s[j]);
        EXPECT_EQ(b.current_a[j], prev.current_a[j]);
      }
    }
    prev = b;
  }
  // Binomial: mean 4000, sd sqrt(40000 * 0.1 * 0.9) = 60; 5 sd.
  EXPECT_NEAR(missed, 0.1 * 2 * n, 300);
}

// The clamped base does not move, and the energy balance of the joints closes: the
// clamp does no work (the same ledger check as the drops, docs/sim.md).
TEST(SimClamp, BaseHeldAndEnergyBalanced) {
  sim::LegSimulator simulator(simtest::leg(), simtest::sim_config());
  sim::ExcitationSpec spec;
  spec.duration_s = 3.0;
  sim::ExcitationController ctrl(spec, simulator.model());
  const sim::RunResult r = sim::run_excitation(simulator, spec, ctrl);
  ASSERT_EQ(r.termination, sim::Termination::kDuration) << r.message;
  EXPECT_EQ(r.final_state.q[0], spec.hip_height_m);
  EXPECT_EQ(r.final_state.v[0], 0.0);
  EXPECT_EQ(ctrl.samples().size(), 3001u);
  const double mech = r.final_mechanical_energy_j - r.initial_mechanical_energy_j;
  const double into_joints = -(r.energy.battery_net_j + r.energy.copper_j + r.energy.friction_j);
  // rtol 1e-10 on ~1e2 J of throughput: agreement to 1e-6 J is five orders of margin.
  EXPECT_NEAR(mech, into_joints, 1e-6);
  // The joints moved both ways, fast: what the calibration needs.
  double vmax = 0;
  for (const auto& s : ctrl.samples()) vmax = std::max(vmax, std::abs(s.velocity_rad_per_s[1]));
  EXPECT_GT(vmax, 2.0);
}

TEST(SimClamp, RefusesAHipWithinReachOfTheGround) {
  sim::LegSimulator simulator(simtest::leg(), simtest::sim_config());
  sim::ExcitationSpec spec;
  spec.hip_height_m = 0.5;
  sim::ExcitationController ctrl(spec, simulator.model());
  EXPECT_THROW(sim::run_excitation(simulator, spec, ctrl), std::invalid_argument);
}

class StopAfter final : public sim::Controller {
 public:
  explicit StopAfter(int ticks) : left_(ticks) {}
  sim::JointCommands step(const sim::SensorReadings&) override {
    --left_;
    return {};
  }
  bool finished() const override { return left_ <= 0; }

 private:
  int left_;
};

TEST(SimController, FinishedEndsTheRun) {
  sim::LegSimulator simulator(simtest::leg(), simtest::sim_config());
  StopAfter ctrl(25);
  sim::RunOptions o;
  o.stop_when_settled = false;
  const sim::RunResult r = simulator.run(sim::drop_initial_state(simulator.model(), simtest::must_show_drop()), ctrl, 1.0, o);
  EXPECT_EQ(r.termination, sim::Termination::kControllerFinished);
  EXPECT_NEAR(r.end_time_s, 0.024, 1e-12);  // ticks at 0, 1, ..., 24 ms
}

}  // namespace
}  // namespace springbok
