#pragma once
// The executive's tick contract: `Outputs step(const Inputs&)`, once per millisecond.
// The firmware (firmware_app/) and the simulator (sim/) both build Inputs from the
// drives' replies and send Outputs as MIT commands; nothing else crosses this line.
// Plain data only: no allocation, no pointers, trivially copyable (logged and replayed
// byte for byte).
#include <array>
#include <cstdint>

namespace springbok::fsm {

enum class Phase : std::uint8_t {
  kPassive,    ///< at start and after a reset: damped joints, nothing moves
  kSettle,     ///< minimum-jerk move to the thrust table's start pose, then hold
  kStance,     ///< ready: waits for a jump request or, in cyclic mode, the dwell time
  kThrust,     ///< playing the compiled thrust table
  kFlight,     ///< after lift-off: ramp to the landing configuration and impedance
  kTouchdown,  ///< contact detected (one tick)
  kBraking,    ///< landing impedance held, regenerated energy metered
  kRecover,    ///< back to the start pose, then Stance
  kFault,      ///< latched: damped joints, no feed-forward; leaves only by kReset
  kPark,       ///< the controlled stop: to a pose the leg's structure holds, then released to Passive
};

/// Why the executive latched kFault (kNone otherwise).
enum class FaultCode : std::uint8_t {
  kNone,
  kNonFiniteInput,
  kPositionLimit,
  kSpeedLimit,
  kCurrentLimit,
  kBusUnderVoltage,
  kBusOverVoltage,
  kDriveStale,          ///< a joint reading marked not fresh for too long
  kEstimatorUnhealthy,
  kTimeNotMonotonic,
  kTableRefused,        ///< thrust/landing table built for another leg or out of range
  kNonFiniteCommand,    ///< checked after the tick
  kLiftoffNotDetected,  ///< the thrust table ended with the contact detector still attached
  kTouchdownNotDetected,  ///< no touchdown long after the predicted one
  kCommandOutOfRange,   ///< checked after the tick: gains, torque or set point beyond limits
  /// The foot not loaded where the plan needs it and the stance not understood: a thrust
  /// aborted (kStanceLost) and the ground force still not back when the abort's braking
  /// could end; thrust.max_consecutive_aborts aborts in a row; or a foot placement
  /// (Settle / Recover) that timed out with no ground force.
  kStanceLost,
  /// The thrust and landing tables put the stance foot at different places (tip x from
  /// the hip beyond trajectories::kStancePlacementToleranceM): refused at Start.
  kStancePlacementRefused,
};

/// What the user or the test harness asks for this tick.
enum class Request : std::uint8_t {
  kNone,
  kStart,   ///< Passive -> Settle
  kJump,    ///< Stance -> Thrust (one jump)
  kStop,    ///< finish the current jump safely, park the leg (Phase::kPark), then Passive
  kReset,   ///< Fault -> Passive (the only way out of Fault)
};

struct JointReading {
  double position_rad = 0;
  double velocity_rad_per_s = 0;
  double current_a = 0;  ///< measured i_q (the firmware converts the drive's torque field)
  bool fresh = false;    ///< a new reply arrived for this tick
};

struct Inputs {
  double time_s = 0;                    ///< monotonic, from the caller's clock
  std::array<JointReading, 2> joints{}; ///< hip, knee
  double bus_voltage_v = 0;
  Request request = Request::kNone;
};

/// One joint's MIT command: the drive applies kp (q_ref - q) + kd (v_ref - qdot) + tau_ff.
struct JointCommand {
  double position_rad = 0;
  double velocity_rad_per_s = 0;
  double kp_nm_per_rad = 0;
  double kd_nm_s_per_rad = 0;
  double torque_ff_nm = 0;
};

struct Outputs {
  std::array<JointCommand, 2> joints{};  ///< hip, knee
  Phase phase = Phase::kPassive;
  FaultCode fault = FaultCode::kNone;
  std::uint32_t jumps_completed = 0;
  bool contact = true;                   ///< the estimator's contact belief
  double base_height_m = 0;              ///< estimated z_base
  double base_velocity_mps = 0;          ///< estimated vertical velocity
  double regen_energy_j = 0;             ///< metered, since construction
  double last_touchdown_time_s = -1;     ///< -1 before the first touchdown
  // Added after the first contract (appended only, so earlier fields keep their place).
  double last_liftoff_time_s = -1;       ///< -1 before the first lift-off
  double normal_force_n = 0;             ///< the observer's ground-force estimate
  double tip_height_m = 0;               ///< estimated (0 while in contact)
  double predicted_apex_time_s = -1;     ///< of the current/last flight, from lift-off
  double predicted_apex_com_height_m = 0;
  double predicted_touchdown_time_s = -1;
  double predicted_impact_velocity_mps = 0;  ///< the landing table was looked up with this
  double jump_regen_energy_j = 0;        ///< metered from entering Thrust to leaving Braking
  double landing_regen_energy_j = 0;     ///< metered from Touchdown to leaving Braking
  /// Thrusts started since construction: the current/last jump's 1-based index (0
  /// before the first), so a log names its jump without inferring it from phases.
  std::uint32_t jump_index = 0;
  std::uint32_t thrust_aborts = 0;       ///< thrusts aborted by the stance check (kStanceLost)
  /// Settle / Recover: hops of a misplaced foot to the plan's stance (foot_placement), and
  /// of those the ones that timed out without a placed foot.
  std::uint32_t foot_hops = 0;
  std::uint32_t foot_placement_timeouts = 0;
};

}  // namespace springbok::fsm
