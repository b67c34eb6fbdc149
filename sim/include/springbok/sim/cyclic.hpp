#pragma once
// The cyclic jump test (paper Sec. IV-D, Fig. 11; issue 7): the executive in the loop
// jumps N times; each jump is scored against the simulator's truth. Definitions
// (docs/cyclic.md):
// - a jump starts when the executive enters Thrust; its flight is the longest airborne
//   interval (a true lift-off to the next true touchdown) before the next jump, and its
//   landing that interval's touchdown (shorter intervals are hops or bounces);
// - detection delay: the tick at which the executive enters Touchdown minus the true
//   touchdown time (>= 0 by causality; one tick quantises it);
// - a touchdown detection is false when no true touchdown happened in the kMatchWindowS
//   before it; a lift-off detection when the true force is above the release threshold
//   or no true lift-off comes from kMatchWindowS before to kEarlyReleaseWindowS after;
// - regenerated energy of a jump: the simulator's battery ledger (the positive part of
//   the power into the battery, the paper's e_reg) from the true touchdown to the tick
//   the executive leaves Braking; the whole cycle's (Thrust to the next Thrust) too;
// - apex tip height: the true CoM apex over the flight, expressed as the tip height of
//   the plan's apex pose (the landing ramp changes the pose, not the CoM's ballistic);
// - a fall: the knee or hip on the ground or the base at the guide's end while the
//   executive is not in its latched Fault (a damped collapse after a fault is counted
//   apart); a limit violation: an end-stop hit or a joint above its speed limit (the
//   leg config's rating, model::speed_limit_rad_per_s).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "springbok/fsm/executive.hpp"
#include "springbok/sim/executive_controller.hpp"
#include "springbok/sim/leg_sim.hpp"

namespace springbok::sim {

/// A detection is matched to a true event at most this long before it: 10 ticks
/// beyond the 5 ms the issue allows, so a late detection is reported as late (its
/// delay) and not as false.
inline constexpr double kMatchWindowS = 0.05;
/// A lift-off detection may also precede the true lift-off by this much when the true
/// force was already below the release threshold (the leg sliding out on a few N).
inline constexpr double kEarlyReleaseWindowS = 0.02;

struct JumpRecord {
  int index = 0;                      ///< 0-based
  double thrust_start_s = 0;
  double liftoff_true_s = -1, liftoff_detected_s = -1;
  double touchdown_true_s = -1, touchdown_detected_s = -1;
  double detection_delay_s = -1;      ///< -1: not detected
  double impact_velocity_true_mps = 0;  ///< tip's downward speed at the true touchdown
  double predicted_impact_velocity_mps = 0;  ///< the executive's, for the landing lookup
  /// The true CoM apex above the real ground, as the tip height of the plan's apex
  /// pose (apex_com_height_m minus the plan's CoM-over-tip there): comparable with the
  /// table's planned apex tip height whatever pose the landing ramp has reached.
  double apex_tip_height_m = 0;
  double apex_com_height_m = 0;       ///< true CoM apex above the real ground
  double max_tip_height_m = 0;        ///< highest true tip over the flight (the ramp folds the leg)
  double planned_apex_tip_height_m = 0;
  double braking_end_s = -1;          ///< the executive left Braking
  double regen_energy_j = 0;          ///< ledger, true touchdown -> end of Braking
  double cycle_regen_energy_j = 0;    ///< ledger, Thrust start -> next Thrust start (or run end)
  double metered_landing_regen_j = 0; ///< the executive's own meter, same span as regen_energy_j
  int bounces = 0;                    ///< true lift-offs during the landing (before Recover)
  int hops = 0;                       ///< airborne intervals other than the flight, the bounces and the executive's foot hops
  bool completed = false;             ///< the executive counted it
  bool aborted = false;               ///< the stance check aborted its thrust (no apex is scored)
};

struct CyclicResult {
  std::string landing;                ///< optimized | baseline
  std::vector<JumpRecord> jumps;
  std::uint32_t jumps_completed = 0;  ///< the executive's count
  std::vector<std::string> faults;    ///< the executive's: "t = ... s: <fault code> in <phase>", empty when none
  std::string simulator_failure;      ///< the simulator ended the run (integrator), empty when not
  bool fault_latched_and_damped = true;  ///< after every fault: Fault to the end, kp = 0, no feed-forward
  int false_touchdown_detections = 0, false_liftoff_detections = 0, missed_touchdowns = 0;
  int end_stop_hits = 0;
  int speed_limit_violations = 0;     ///< log rows with a joint above its speed limit
  double max_joint_speed_rad_per_s = 0;  ///< true, over the run
  bool fell = false;                  ///< see the header comment
  /// The deepest the true tip went below the ground in a flight row (the simulator's
  /// touchdown root lies 1e-8 m deep after a lift-off; more is a missed touchdown).
  double max_tip_depth_in_flight_m = 0;
  /// Thrusts the executive's stance check aborted (kStanceLost), and of those the false
  /// ones: over the check's window ending at the abort's tick the foot stayed on the
  /// ground and its true normal force averaged at or above thrust.stance_min_force_n.
  int thrust_aborts = 0, false_thrust_aborts = 0;
  /// The executive's hops of a misplaced foot in Settle / Recover, and of them the ones
  /// that timed out without placing it (fsm::Outputs).
  std::uint32_t foot_hops = 0, foot_placement_timeouts = 0;
  /// Per abort: the lowest true normal force over the check's window before it [N].
  std::vector<double> abort_true_min_force_n;
  bool collapsed_after_fault = false;
  std::string termination;
  double total_regen_energy_j = 0;    ///< sum of the jumps' regen_energy_j
  double run_regen_energy_j = 0;      ///< ledger over the whole run
  double simulated_s = 0, wall_time_s = 0;
  double cpu_time_s = 0;              ///< the run's thread CPU time (one core, whatever else the machine runs)
  RunResult run;                      ///< the simulator's log (when kept)
  std::vector<ExecutiveTick> ticks;   ///< the executive's (when kept)
};

struct CyclicSpec {
  int jumps = 15;
  fsm::LandingMode landing = fsm::LandingMode::kOptimized;
  bool keep_logs = false;             ///< keep RunResult::log and the ticks in the result
  /// Called with the count each time a jump completes (progress); may be empty.
  std::function<void(std::uint32_t jumps_completed)> on_jump;  ///< ExecutiveController::Options::on_jump
};

/// Runs the executive (built on `nominal_leg`, the leg it believes in) against the
/// simulated `plant_leg` (the same or perturbed). `executive_config`'s stance mode is
/// set to cyclic here. The leg starts at rest standing on the real ground in the
/// thrust table's start pose.
CyclicResult run_cyclic(const model::LegConfig& plant_leg, const SimConfig& sim_config, const model::LegConfig& nominal_leg,
                        const fsm::ExecutiveConfig& executive_config, const trajectories::ThrustTable& thrust,
                        const trajectories::LandingTable& landing, const CyclicSpec& spec);

/// The per-jump table (one row per jump and run), for --csv and the Fig. 11 plot.
void write_cyclic_csv(std::ostream& out, const std::vector<const CyclicResult*>& runs);
/// The executive's tick log (phase, fault, contact belief, estimates, commands).
void write_executive_csv(std::ostream& out, const std::vector<ExecutiveTick>& ticks);

}  // namespace springbok::sim
