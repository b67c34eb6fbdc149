// The controlled stop in the simulator, from every phase: the shipped max_height table
// and the optimised landing, the leg standing at the table's start pose (the stance's
// crouch, knee ~1.9 rad, where a damped leg folds onto its end stop). A Stop request
// in Settle, Stance, Thrust, Flight, Touchdown, Braking or Recover ends in Park and
// then Passive without a fault, an end-stop hit or a fall; in Passive (damped, no
// stiffness, no feed-forward) the leg then stands on its structure and joint friction:
// over the next second its joints move less than the tolerance below.
#include <cmath>

#include <gtest/gtest.h>

#include "executive_sim.hpp"
#include "springbok/sim/sim_config.hpp"
#include "springbok/trajectories/landing_table.hpp"
#include "springbok/trajectories/thrust_table.hpp"

namespace springbok::fsm {
namespace {

const model::LegConfig& leg() {
  static const model::LegConfig c = model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");
  return c;
}

struct StopRun {
  sim::RunResult result;
  testing::ExecutiveController* ctl = nullptr;
  bool stop_sent = false;
  double passive_s = -1;  ///< when the executive reached Passive after the stop
  std::vector<Outputs> outputs;
  std::vector<Inputs> inputs;
};

// One jump requested at the first Stance; the Stop at the first tick in `stop_in` (Settle:
// 0.5 s into it); the run ends 1 s after Passive.
StopRun stop_in_phase(Phase stop_in) {
  sim::LegSimulator simulator(leg(), sim::load_sim_config(SPRINGBOK_CONFIG_DIR "/sim.yaml"));
  const trajectories::ThrustTable& table = *trajectories::find_thrust_table("max_height");
  Executive ex(simulator.model(), load_executive_config(SPRINGBOK_CONFIG_DIR "/executive.yaml"), table,
               trajectories::landing_table(), LandingMode::kOptimized);
  testing::ExecutiveController ctl(ex);
  StopRun run;
  bool jumped = false;
  ctl.request_at = [&](double t) {
    if (t == 0.0) return Request::kStart;
    const Phase p = ex.phase();
    if (!run.stop_sent && p == stop_in && (p != Phase::kSettle || t >= 0.5)) {
      run.stop_sent = true;
      return Request::kStop;
    }
    if (!jumped && !run.stop_sent && p == Phase::kStance) {
      jumped = true;
      return Request::kJump;
    }
    return Request::kNone;
  };
  ctl.finished_when = [&] {
    if (run.stop_sent && run.passive_s < 0 && ex.phase() == Phase::kPassive) run.passive_s = ctl.inputs.back().time_s;
    return run.passive_s >= 0 && ctl.inputs.back().time_s >= run.passive_s + 1.0;
  };
  sim::RunOptions opt;
  opt.stop_when_settled = false;
  opt.record_log = false;
  run.result = simulator.run(testing::table_start_state(simulator.model(), table), ctl, 20.0, opt);
  run.outputs = ctl.outputs;
  run.inputs = ctl.inputs;
  return run;
}

TEST(ParkSim, AStopInEveryPhaseParksTheLegWhereItsStructureHoldsIt) {
  for (Phase p : {Phase::kSettle, Phase::kStance, Phase::kThrust, Phase::kFlight, Phase::kTouchdown, Phase::kBraking,
                  Phase::kRecover}) {
    SCOPED_TRACE(to_string(p));
    const StopRun run = stop_in_phase(p);
    ASSERT_TRUE(run.stop_sent) << "never in that phase";
    ASSERT_GE(run.passive_s, 0) << "not in Passive by the end; last phase " << to_string(run.outputs.back().phase);
    EXPECT_EQ(run.result.termination, sim::Termination::kControllerFinished) << sim::to_string(run.result.termination);
    EXPECT_EQ(run.result.end_stop_hits, 0);
    bool parked = false;
    for (const Outputs& o : run.outputs) {
      ASSERT_EQ(o.fault, FaultCode::kNone) << to_string(o.fault);
      parked |= o.phase == Phase::kPark;
    }
    EXPECT_TRUE(parked);
    // A jump stopped in its thrust or later is finished first (landed, braked, recovered).
    const bool jumping = p != Phase::kSettle && p != Phase::kStance;
    EXPECT_EQ(run.outputs.back().jumps_completed, jumping ? 1u : 0u);
    // In Passive: damped only, and the leg stays where the park put it. Tolerance:
    // the joints' smoothed Coulomb friction (tanh(20 v)) lets a held torque creep at
    // ~tau / (20 K_fs) (the knee's ~4 Nm: ~2 mrad/s), 0.02 rad in a second is ten times that.
    std::size_t k0 = 0;
    while (run.inputs[k0].time_s < run.passive_s) ++k0;
    const Inputs& first = run.inputs[k0];
    const Inputs& last = run.inputs.back();
    for (std::size_t k = k0; k < run.outputs.size(); ++k)
      for (const JointCommand& c : run.outputs[k].joints) {
        ASSERT_EQ(c.kp_nm_per_rad, 0.0);
        ASSERT_EQ(c.torque_ff_nm, 0.0);
      }
    for (int j = 0; j < 2; ++j) {
      EXPECT_NEAR(last.joints[j].position_rad, first.joints[j].position_rad, 0.02) << "joint " << j;
      EXPECT_LT(std::abs(last.joints[j].velocity_rad_per_s), 0.05) << "joint " << j;
    }
    // Parked standing (the knee nearly straight), not folded.
    EXPECT_LT(std::abs(last.joints[1].position_rad), 0.5);
  }
}

}  // namespace
}  // namespace springbok::fsm
