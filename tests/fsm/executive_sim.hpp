#pragma once
// Test harness shared by the fsm and estimation tests: the Executive inside the
// simulator (software in the loop, as the cyclic adapter does it) and a synthetic thrust
// table recorded from the simulator itself, for the machine's tests until the
// optimised tables exist (it is a feasible jump of the simulated leg, not an optimum:
// no jump result is claimed from it).
#include <array>
#include <functional>
#include <memory>
#include <vector>

#include "springbok/fsm/executive.hpp"
#include "springbok/sim/leg_sim.hpp"

namespace springbok::testing {

/// The leg at rest with joints at q and the tip on the ground.
sim::LegState standing_state(const model::Model& m, const model::Vec2& q);
/// Standing at the table's start pose: the foot where the plan puts it (on the guide
/// the tip cannot be re-placed in stance without sliding, docs/executive.md).
inline sim::LegState table_start_state(const model::Model& m, const trajectories::ThrustTable& t) {
  return standing_state(m, model::Vec2(t.samples[0].q_rad[0], t.samples[0].q_rad[1]));
}

/// A thrust table recorded from a fixed-impedance push of the simulated leg from a
/// crouch: the simulator's 1 kHz states and drive currents up to the apex. The
/// samples live in the struct (keep it alive while the table is used).
struct RecordedTable {
  std::vector<trajectories::ThrustSample> samples;
  trajectories::ThrustTable table{};
  double true_liftoff_time_s = 0;
  double true_apex_tip_height_m = 0;
  double max_speed_rad_per_s = 0;  ///< of either joint (a table must stay below the limit)
};
std::unique_ptr<RecordedTable> record_push_table(const model::LegConfig& leg, const sim::SimConfig& sim_config);

/// Runs an Executive as the simulator's controller: readings become Inputs (every
/// reply fresh unless `drop_reply` says otherwise), Outputs become drive commands.
class ExecutiveController final : public sim::Controller {
 public:
  explicit ExecutiveController(fsm::Executive& ex) : ex_(ex) {}
  sim::JointCommands step(const sim::SensorReadings& r) override;
  bool finished() const override { return finished_when(); }

  /// Request for the tick at time t (default: kStart at the first tick).
  std::function<fsm::Request(double)> request_at = [](double t) {
    return t == 0.0 ? fsm::Request::kStart : fsm::Request::kNone;
  };
  /// Whether joint j's reply at tick k is missed.
  std::function<bool(long, int)> drop_reply = [](long, int) { return false; };
  /// Ends the run after a tick (default: never; the run's duration ends it).
  std::function<bool()> finished_when = [] { return false; };
  /// Called around every step() (the allocation test counts inside).
  std::function<void(bool)> around_step = [](bool) {};
  std::vector<fsm::Inputs> inputs;
  std::vector<fsm::Outputs> outputs;
  /// The executive's Outputs byte for byte (padding included), for replay comparisons.
  std::vector<std::array<unsigned char, sizeof(fsm::Outputs)>> output_bytes;

 private:
  fsm::Executive& ex_;
  long tick_ = 0;
};

}  // namespace springbok::testing
