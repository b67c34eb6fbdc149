#pragma once
// Software in the loop: the jump executive (fsm::Executive, the same step() the
// firmware calls) as the simulator's controller. Sensor readings become fsm::Inputs
// (the simulated drive's measured current is i_q; a missed reply arrives as
// fresh = false with the previous values held, as the firmware hands it over), the
// executive's Outputs become the MIT commands, and every tick's phase, contact belief
// and estimates are recorded for the analysis (sim/src/cyclic.cpp).
#include <cstdint>
#include <functional>
#include <vector>

#include "springbok/fsm/executive.hpp"
#include "springbok/sim/controller.hpp"

namespace springbok::sim {

/// One tick of the executive as the analysis needs it.
struct ExecutiveTick {
  double time_s = 0;
  fsm::Phase phase = fsm::Phase::kPassive;
  fsm::FaultCode fault = fsm::FaultCode::kNone;
  bool contact = true;
  std::array<bool, 2> fresh{};
  std::uint32_t jumps_completed = 0;
  std::uint32_t jump_index = 0, thrust_aborts = 0;
  std::uint32_t foot_hops = 0, foot_placement_timeouts = 0;  ///< Settle / Recover (fsm::Outputs)
  double base_height_m = 0, base_velocity_mps = 0;
  double normal_force_n = 0, tip_height_m = 0;
  double regen_energy_j = 0;            ///< metered by the executive since the start
  double landing_regen_energy_j = 0;    ///< metered, last landing (set on leaving Braking)
  double last_touchdown_time_s = -1, last_liftoff_time_s = -1;
  double predicted_apex_com_height_m = 0, predicted_touchdown_time_s = -1, predicted_impact_velocity_mps = 0;
  JointCommands command{};
};

class ExecutiveController final : public Controller {
 public:
  struct Options {
    /// Jumps to run: the run ends when the executive has completed this many and is
    /// back in Stance (its cyclic mode jumps on after the dwell; we stop it there).
    std::uint32_t jumps = 15;
    /// After a fault latches, the run goes on this long (the latched, damped state is
    /// part of what is tested), then ends.
    double after_fault_s = 1.0;
    /// Called with the count each time a jump completes (a tool's progress line); may be empty.
    std::function<void(std::uint32_t jumps_completed)> on_jump;
  };
  /// `executive` must be in cyclic stance mode (ExecutiveConfig::stance.mode) for
  /// more than one jump; it is driven from Passive with Request::kStart.
  ExecutiveController(fsm::Executive& executive, const Options& options, std::size_t expected_ticks = 0);

  JointCommands step(const SensorReadings& readings) override;
  bool finished() const override { return finished_; }

  const std::vector<ExecutiveTick>& ticks() const { return ticks_; }
  /// Time the first fault latched (-1: none).
  double first_fault_time_s() const { return first_fault_s_; }

 private:
  fsm::Executive& exec_;
  Options options_;
  fsm::Inputs inputs_{};
  bool started_ = false, finished_ = false;
  double first_fault_s_ = -1;
  std::vector<ExecutiveTick> ticks_;
};

}  // namespace springbok::sim
