#pragma once
// The jump executive: one call per millisecond, `step(inputs) -> outputs`, carrying the
// leg through Passive, Settle, Stance, Thrust, Flight, Touchdown, Braking, Recover and
// Fault (docs/executive.md). A phase machine in the style of the MIT Cheetah control
// FSM: each phase has on_enter / run / check_transition / on_exit, the transitions are
// one table (transitions.hpp), and a safety check runs before and after every tick.
//
// Run-time rules (ARCHITECTURE.md): everything is sized at construction; step()
// allocates nothing, reads no clock (time is an input), does no I/O, and the same
// sequence of Inputs gives bit-identical Outputs.
#include <array>
#include <cstdint>

#include "springbok/estimation/base_estimator.hpp"
#include "springbok/estimation/contact_detector.hpp"
#include "springbok/estimation/energy_meter.hpp"
#include "springbok/estimation/momentum_observer.hpp"
#include "springbok/fsm/executive_config.hpp"
#include "springbok/fsm/executive_io.hpp"
#include "springbok/fsm/transitions.hpp"
#include "springbok/model/leg_model.hpp"
#include "springbok/trajectories/landing_table.hpp"
#include "springbok/trajectories/thrust_table.hpp"

namespace springbok::fsm {

/// Which landing the Flight phase ramps to: the optimised table looked up at the
/// predicted impact velocity, or the fixed baseline of config/landing.yaml.
enum class LandingMode : std::uint8_t { kOptimized, kBaseline };

/// The foot-placement pairing (trajectories::stance_placement): with the optimised
/// landing, a thrust table and a landing table that put the stance foot at different
/// places latch Fault(kStancePlacementRefused) on Request::kStart. kWaived is for test
/// tables no landing table was made for (a push recorded from the simulator, a synthetic
/// hold); the baseline landing (issue 6's fixed comparison) claims no placement.
enum class PlacementCheck : std::uint8_t { kRequired, kWaived };

class Executive {
 public:
  /// Copies what it needs (the model is rebuilt with the rotor inertia in B, the form
  /// in which the observer's joint torque is the drive torque minus friction); the
  /// tables are static data and must outlive the executive. Tables built for another
  /// leg are not refused here but latch Fault(kTableRefused) on Request::kStart.
  Executive(const model::Model& model, const ExecutiveConfig& config, const trajectories::ThrustTable& thrust,
            const trajectories::LandingTable& landing, LandingMode landing_mode,
            PlacementCheck placement = PlacementCheck::kRequired);
  Executive(const Executive&) = delete;
  Executive& operator=(const Executive&) = delete;

  /// One tick. The reference stays valid until the next call.
  const Outputs& step(const Inputs& in);
  /// Back to the state right after construction (Passive, meters at zero).
  void reset();

  const Outputs& outputs() const { return out_; }
  Phase phase() const { return phase_; }
  LandingMode landing_mode() const { return landing_mode_; }
  const trajectories::ThrustTable& thrust_table() const { return thrust_; }
  const model::Model& model() const { return model_; }
  /// Estimators, for tests and logs.
  const estimation::MomentumObserver& observer() const { return observer_; }
  const estimation::ContactDetector& detector() const { return detector_; }
  const estimation::BaseEstimator& base() const { return base_; }
  const estimation::EnergyMeter& energy() const { return meter_; }
  /// The landing the current/last flight ramps to.
  const trajectories::LandingGains& landing_gains() const { return landing_; }
  /// The event the last tick's checks found.
  Event last_event() const { return last_event_; }

 private:
  struct PhaseOps {
    void (Executive::*on_enter)();
    void (Executive::*run)();
    Event (Executive::*check_transition)();
    void (Executive::*on_exit)();
  };
  static const std::array<PhaseOps, kNumPhases> kPhaseOps;

  // One tick, in order.
  void ingest(const Inputs& in);
  FaultCode check_before() const;
  void estimate();
  FaultCode check_after() const;
  void transition(Event e);
  void fill_outputs();

  // Phases.
  void enter_passive();
  void run_passive();
  Event check_passive();
  void enter_settle();
  void run_settle();
  Event check_settle();
  void enter_stance();
  void run_stance();
  Event check_stance();
  void enter_thrust();
  void run_thrust();
  Event check_thrust();
  void enter_flight();
  void run_flight();
  Event check_flight();
  void enter_touchdown();
  void run_landing_impedance();
  Event check_touchdown();
  void enter_braking();
  Event check_braking();
  void exit_braking();
  void enter_recover();
  void run_recover();
  Event check_recover();
  void enter_fault();
  void run_fault();
  Event check_fault();
  void enter_park();
  void run_park();
  Event check_park();
  void nothing() {}

  // Helpers.
  void damped(const Pair& kd);
  /// Joint torques that hold pose q with the tip on the ground, the ground force
  /// vertical (statics of model/'s gravity terms).
  model::Vec2 stance_hold_torque(const model::Vec2& q);
  /// Minimum-jerk set point from `from` to the start pose, with the stance hold torque.
  void move_to_start(const model::Vec2& from, double elapsed_s, double duration_s, const Gains& gains);
  /// The foot is where the plan's stance holds it: tip x from the hip (model/'s
  /// kinematics) within foot_placement.tolerance_m of the start pose's.
  bool foot_at_plan_stance() const;
  /// Settle / Recover: the move to the start pose from where the leg is, then (place_foot)
  /// a hop of a misplaced foot. place_foot answers `placed_event` once the move is held
  /// (`move_held`) and the foot placed, or the hop timed out; kStanceLost when it timed
  /// out with the foot unloaded.
  void begin_move_to_start();
  void move_then_hop(double move_s);
  Event place_foot(bool move_held, Event placed_event);
  /// Both joints slower than braking.rest_speed_rad_per_s (Braking's rest, Recover's placed foot).
  bool joints_still() const;
  /// The shortest minimum-jerk move of joint j by dq_rad (>= 0) whose peak speed,
  /// 1.875 dq / T, stays within thrust.speed_guard_fraction of the joint's rating.
  double min_jerk_within_speed_guard_s(int j, double dq_rad) const;
  int table_index() const;
  double thrust_feedforward(const trajectories::ThrustSample& s, int joint) const;
  /// The shortest minimum-jerk move from `from` to `to` that keeps the foot loaded with
  /// at least (1 - recover.max_unloading) of the weight.
  double unloading_duration_s(const model::Vec2& from, const model::Vec2& to);
  /// Park: the most bent pose, with the foot where it is at `from`, whose stance hold
  /// torques are within park.max_friction_fraction of each joint's static friction.
  model::Vec2 park_pose(const model::Vec2& from);
  /// From the base estimator's lift-off state: apex and touchdown prediction, landing
  /// gains, ramp timing (at Flight entry, and again if the estimator restarts the flight).
  void plan_landing();
  /// Thrust (and the table's flight part): keeps joint j within its rated speed.
  void guard_speed(int j);
  double elapsed() const { return time_s_ - phase_entry_s_; }
  /// The stance check: the observer's ground force averaged over the last
  /// thrust.stance_check_window_s is below thrust.stance_min_force_n (false until the
  /// window has filled since the last observer restart).
  bool ground_force_lost() const;

  model::Model model_;
  ExecutiveConfig config_;
  const trajectories::ThrustTable& thrust_;
  const trajectories::LandingTable& landing_table_;
  LandingMode landing_mode_;
  bool tables_ok_ = false;
  bool placement_ok_ = false;  ///< the tables' stance tip x agree (or the check does not apply)
  model::Vec2 start_q_ = model::Vec2::Zero();

  estimation::MomentumObserver observer_;
  estimation::BaseEstimator base_;
  estimation::ContactDetector detector_;
  estimation::EnergyMeter meter_;
  model::Data data_;

  // Tick state.
  Outputs out_;
  Phase phase_ = Phase::kPassive;
  FaultCode fault_ = FaultCode::kNone;
  Event last_event_ = Event::kNone;
  Request request_ = Request::kNone;
  bool first_tick_ = true;
  bool input_finite_ = true;
  double time_s_ = 0, prev_time_s_ = 0, dt_s_ = 0;
  model::Vec2 q_ = model::Vec2::Zero(), v_ = model::Vec2::Zero(), i_ = model::Vec2::Zero();
  model::Vec2 accel_rad_per_s2_ = model::Vec2::Zero();  ///< joint acceleration from the last two fresh readings (speed guard)
  std::array<int, 2> stale_ticks_{};
  double bus_v_ = 0;
  estimation::ContactEdge edge_ = estimation::ContactEdge::kNone;
  std::array<JointCommand, 2> cmd_{};

  // Phase state.
  double phase_entry_s_ = 0;
  bool stop_pending_ = false;
  bool start_pending_ = false;  ///< Start asked in Passive, waiting for fresh readings of both joints
  model::Vec2 move_from_q_ = model::Vec2::Zero();  ///< Settle / Recover start
  double thrust_start_s_ = 0;
  model::Vec2 start_error_ = model::Vec2::Zero();  ///< pose minus the table's start at Thrust entry
  double recover_duration_s_ = 0;
  double hop_from_s_ = -1;      ///< Settle / Recover: when the foot's re-placing hop began (< 0: none)
  model::Vec2 hop_from_q_ = model::Vec2::Zero();
  double hop_duration_s_ = 0;   ///< foot_placement.hop_blend_s, longer for a far hop (speed guard)
  double placed_s_ = 0;         ///< how long the hopped foot has been placed, loaded and still
  bool foot_unplaced_ = false;  ///< the last Settle / Recover ended without a placed foot
  double observer_dt_s_ = 0;  ///< time since the observer's last update (it skips missed replies)
  estimation::BallisticPrediction prediction_;
  trajectories::LandingGains landing_{};
  bool landing_refused_ = false;
  double earliest_touchdown_s_ = 0, ramp_start_s_ = 0, ramp_end_s_ = 0;
  int ramp_from_index_ = 0;  ///< the table sample the landing ramp starts from
  double rest_s_ = 0;
  double jump_energy_start_j_ = 0, landing_energy_start_j_ = 0;
  // The stance check's window of the observer's ground force (a ring; at most 64 ticks).
  std::array<double, kMaxStanceCheckWindowTicks> force_window_{};
  int consecutive_aborts_ = 0;  ///< stance-check aborts since the last lift-off
  int force_window_ticks_ = 1;   ///< the configured window in ticks
  int liftoff_window_from_index_ = 0;  ///< the thrust table's sample where the lift-off window opens
  int force_window_filled_ = 0;  ///< samples since the last observer restart (capped)
  int force_window_next_ = 0;
  bool stance_abort_ = false;    ///< this Braking is a thrust's abort, not a landing
  double stance_check_from_s_ = 0;  ///< the thrust's stance check is armed from this time
  double start_tip_x_m_ = 0;     ///< the plan's start pose: tip x relative to the hip
  model::Vec2 park_from_q_ = model::Vec2::Zero(), park_q_ = model::Vec2::Zero();  ///< Park: from, to
  double park_move_s_ = 0;   ///< Park: the move's duration (park.duration_s or longer)
  double park_still_s_ = 0;  ///< Park, released: how long the joints have been still
};

}  // namespace springbok::fsm
