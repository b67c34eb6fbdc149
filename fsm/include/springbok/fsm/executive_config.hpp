#pragma once
// The executive's settings (config/executive.yaml, strict: unknown keys and values out
// of range are refused with file:line:key and what was expected). SI units, radians.
#include <array>
#include <string>

#include "springbok/estimation/contact_detector.hpp"
#include "springbok/model/strict_yaml.hpp"

namespace springbok::fsm {

using Pair = std::array<double, 2>;  ///< hip, knee

struct Gains {
  Pair kp_nm_per_rad{};
  Pair kd_nm_s_per_rad{};
};

enum class StanceMode : unsigned char { kOnRequest, kCyclic };
/// What the thrust feed-forward is: the plan's drive torque Kt i_q / eta (friction and
/// rotor inertia included, which the drive itself does not add) or its link torque.
enum class ThrustFeedforward : unsigned char { kPlanCurrent, kPlanLinkTorque };

/// The longest stance-check window the executive holds, in ticks (a fixed array).
inline constexpr int kMaxStanceCheckWindowTicks = 64;

struct ExecutiveConfig {
  std::string source;
  double tick_s = 0.001;                  ///< nominal period (stale-reading extrapolation)
  Pair passive_damping_nm_s_per_rad{};
  Pair fault_damping_nm_s_per_rad{};
  struct {
    double duration_s = 0;                ///< minimum-jerk move to the start pose
    double hold_s = 0;
    Gains gains;                          ///< also Stance and Recover
  } settle;
  struct {
    StanceMode mode = StanceMode::kOnRequest;
    double dwell_s = 0;                   ///< cyclic: time in Stance before the next jump
  } stance;
  struct {
    Gains gains;
    ThrustFeedforward feedforward = ThrustFeedforward::kPlanCurrent;
    double liftoff_window_s = 0;          ///< lift-off accepted from this long before the plan's on
    double start_blend_s = 0;             ///< the start pose's error fades out of the set point over this
    /// Above this fraction of a joint's rated speed (model::speed_limit_rad_per_s), the
    /// feed-forward that drives it faster tapers to zero at the rating.
    double speed_guard_fraction = 0;
    /// The stance check: before the lift-off window the plan assumes the foot loaded
    /// (config/takeoff.yaml keeps f_z >= 30 N); the observer's ground force averaged over
    /// this window below stance_min_force_n aborts the thrust (Event::kStanceLost).
    double stance_check_window_s = 0;
    double stance_min_force_n = 0;
    /// A thrust from a foot not placed (foot_placement) is a re-placement: the start blend
    /// lifts the foot across, so the check is armed only this long after the thrust's start.
    double stance_check_replaced_from_s = 0;
    /// This many aborts in a row (no thrust in between that lifted off) latch
    /// Fault(kStanceLost): a leg whose every thrust aborts stops and says so.
    int max_consecutive_aborts = 0;
  } thrust;
  struct {
    double touchdown_window_s = 0;        ///< earliest plausible touchdown: predicted minus this
    double touchdown_tip_height_m = 0;    ///< and only with the estimated tip below this
    double ramp_margin_s = 0;             ///< the landing ramp ends this long before the earliest touchdown
    double min_ramp_s = 0;
    double ramp_max_acceleration_rad_per_s2 = 0;  ///< the landing ramp's peak joint acceleration
    double touchdown_timeout_s = 0;       ///< fault: no touchdown this long after the predicted one
    double impact_velocity_clamp_mps = 0; ///< predictions this far outside the table's range are clamped
  } flight;
  struct {
    double rest_speed_rad_per_s = 0;
    double rest_hold_s = 0;
    double min_duration_s = 0;
    double max_duration_s = 0;
    /// Touchdown/Braking: within this of an end stop (before the safety margin) a joint
    /// moving outward gets a spring-damper torque against it on top of the landing
    /// impedance (a landing tuned for the nominal leg folds a heavier one onto the stop).
    double soft_stop_zone_rad = 0;
    std::array<double, 2> soft_stop_kp_nm_per_rad{};
    std::array<double, 2> soft_stop_kd_nm_s_per_rad{};
  } braking;
  struct {
    double duration_s = 0;                ///< at least; longer when max_unloading asks
    double hold_s = 0;
    double max_unloading = 0;             ///< fraction of the weight the motion may take off the foot
  } recover;
  /// The controlled stop (Phase::kPark): a Stop in Settle or Stance stands the leg up along
  /// the foot's line to a pose its structure and joint friction hold, then releases it.
  struct {
    double duration_s = 0;            ///< the move, at least (longer when recover.max_unloading asks)
    double hold_s = 0;                ///< held there with the settle gains and the hold torque
    double release_s = 0;             ///< then kp and the hold torque fade to zero (the damping stays)
    double rest_timeout_s = 0;        ///< released: Passive once still, or after this
    double max_friction_fraction = 0; ///< the pose: hold torques within this of each joint's static friction
    double min_knee_bend_rad = 0;     ///< the straightest pose considered (the knee's singularity kept away)
  } park;
  /// Settle and Recover end with the foot at the plan's stance (config/executive.yaml).
  struct {
    double tolerance_m = 0;   ///< placed: tip x from the hip within this of the start pose's
    double hop_blend_s = 0;   ///< a misplaced foot: minimum-jerk to the start pose under the thrust's gains
    double hold_s = 0;        ///< placed, loaded and still this long
    double timeout_s = 0;     ///< after the hop began: on without a placed foot (Fault if unloaded)
  } foot_placement;
  struct {
    double position_margin_rad = 0;       ///< fault this close to an end stop
    double speed_limit_factor = 0;        ///< fault above this times the joint's speed limit
    double current_margin_a = 0;          ///< fault above the peak current plus this
    Pair bus_voltage_range_v{};
    int max_stale_ticks = 0;              ///< consecutive missed replies tolerated
    double max_tick_gap_s = 0;            ///< time step above this: stale clock
    double max_kp_nm_per_rad = 0;         ///< command check after the tick
    double max_kd_nm_s_per_rad = 0;
    Pair base_height_range_m{};           ///< estimator health
  } safety;
  struct {
    double observer_gain_per_s = 0;
    estimation::ContactDetectorConfig contact;
  } estimation;
};

ExecutiveConfig load_executive_config(const std::string& path);

/// The stance a thrust needs to re-place a foot a landing left elsewhere before its
/// check arms: the executive refuses shorter tables with a landing that places no foot.
inline double stance_needed_to_replace_foot_s(const ExecutiveConfig& c) {
  return c.thrust.stance_check_replaced_from_s + c.thrust.stance_check_window_s;
}
ExecutiveConfig parse_executive_config(const std::string& yaml_text, const std::string& name);
ExecutiveConfig read_executive_config(const model::StrictNode& root);

}  // namespace springbok::fsm
