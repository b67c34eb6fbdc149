#include "springbok/fsm/executive.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "springbok/model/actuator.hpp"
#include "springbok/model/config_hash.hpp"
#include "springbok/trajectories/stance_placement.hpp"

namespace springbok::fsm {

using model::Vec2;
using model::Vec3;

namespace {

bool finite(double x) { return std::isfinite(x); }

/// The minimum-jerk blend s(x) = 10 x^3 - 15 x^4 + 6 x^5 on x in [0, 1] and its first
/// two derivatives in x.
struct MinJerkPoint {
  double s, ds_dx, d2s_dx2;
};
MinJerkPoint min_jerk_unit(double x) {
  return {x * x * x * (10.0 + x * (-15.0 + 6.0 * x)), 30.0 * x * x * (1.0 - x) * (1.0 - x),
          60.0 * x * (1.0 - x) * (1.0 - 2.0 * x)};
}

/// The blend over [0, T] (held at its ends outside) and ds/dt.
void min_jerk(double t, double T, double& s, double& ds_dt) {
  if (t <= 0) {
    s = 0;
    ds_dt = 0;
    return;
  }
  if (t >= T) {
    s = 1;
    ds_dt = 0;
    return;
  }
  const MinJerkPoint p = min_jerk_unit(t / T);
  s = p.s;
  ds_dt = p.ds_dx / T;
}

Vec2 sample_q(const trajectories::ThrustSample& s) { return {s.q_rad[0], s.q_rad[1]}; }

}  // namespace

// The phase table: which member does what in each phase (indexed by Phase).
const std::array<Executive::PhaseOps, kNumPhases> Executive::kPhaseOps = {{
    {&Executive::enter_passive, &Executive::run_passive, &Executive::check_passive, &Executive::nothing},
    {&Executive::enter_settle, &Executive::run_settle, &Executive::check_settle, &Executive::nothing},
    {&Executive::enter_stance, &Executive::run_stance, &Executive::check_stance, &Executive::nothing},
    {&Executive::enter_thrust, &Executive::run_thrust, &Executive::check_thrust, &Executive::nothing},
    {&Executive::enter_flight, &Executive::run_flight, &Executive::check_flight, &Executive::nothing},
    {&Executive::enter_touchdown, &Executive::run_landing_impedance, &Executive::check_touchdown, &Executive::nothing},
    {&Executive::enter_braking, &Executive::run_landing_impedance, &Executive::check_braking, &Executive::exit_braking},
    {&Executive::enter_recover, &Executive::run_recover, &Executive::check_recover, &Executive::nothing},
    {&Executive::enter_fault, &Executive::run_fault, &Executive::check_fault, &Executive::nothing},
    {&Executive::enter_park, &Executive::run_park, &Executive::check_park, &Executive::nothing},
}};

Executive::Executive(const model::Model& model, const ExecutiveConfig& config, const trajectories::ThrustTable& thrust,
                     const trajectories::LandingTable& landing, LandingMode landing_mode, PlacementCheck placement)
    : model_(model::Model::from_config(model.config, model::ModelOptions{.rotor_inertia_in_mass_matrix = true})),
      config_(config),
      thrust_(thrust),
      landing_table_(landing),
      landing_mode_(landing_mode),
      observer_(model_, config.estimation.observer_gain_per_s),
      base_(model_),
      detector_(config.estimation.contact),
      meter_(model_) {
  const std::uint64_t leg = model::leg_config_hash(model_.config);
  tables_ok_ = thrust_.provenance.leg_config_hash == leg && landing_table_.provenance.leg_config_hash == leg &&
               thrust_.num_samples > thrust_.stance_samples && thrust_.stance_samples > 0 && thrust_.dt_s > 0;
  // The baseline landing (issue 6's fixed q [0.6, 0.6]) places no foot: its stance is at
  // tip x -0.17 m. Recover hops the foot to the plan's stance; if that times out the next
  // thrust re-places it in a hop the stance check waits out (stance_check_replaced_from_s),
  // and a table whose whole stance is shorter than that would lift off in the hop, so it
  // is refused with the baseline landing.
  const bool outlasts_replacement = thrust_.stance_samples * thrust_.dt_s >= stance_needed_to_replace_foot_s(config);
  placement_ok_ = placement == PlacementCheck::kWaived ||
                  (landing_mode_ == LandingMode::kBaseline
                       ? outlasts_replacement
                       : tables_ok_ && trajectories::stance_placement_fits(thrust_, landing_table_, model_));
  if (thrust_.num_samples > 0) start_q_ = sample_q(thrust_.samples[0]);
  if (tables_ok_)
    liftoff_window_from_index_ =
        thrust_.stance_samples - static_cast<int>(std::lround(config_.thrust.liftoff_window_s / thrust_.dt_s));
  start_tip_x_m_ = trajectories::tip_x_from_hip_m(model_, start_q_.data());
  force_window_ticks_ = static_cast<int>(
      std::clamp<long>(std::lround(config_.thrust.stance_check_window_s / config_.tick_s), 1, kMaxStanceCheckWindowTicks));
  reset();
}

void Executive::reset() {
  // Outputs are compared byte for byte in replays: zero the padding too.
  std::memset(static_cast<void*>(&out_), 0, sizeof out_);
  out_ = Outputs{};
  phase_ = Phase::kPassive;
  fault_ = FaultCode::kNone;
  last_event_ = Event::kNone;
  first_tick_ = true;
  time_s_ = prev_time_s_ = dt_s_ = 0;
  q_.setZero();
  v_.setZero();
  accel_rad_per_s2_.setZero();
  i_.setZero();
  stale_ticks_ = {};
  meter_.reset();
  base_.reset();
  cmd_ = {};
  start_error_.setZero();
  stop_pending_ = false;
  start_pending_ = false;
  prediction_ = estimation::BallisticPrediction{};
  landing_ = trajectories::LandingGains{};
  move_from_q_.setZero();
  thrust_start_s_ = earliest_touchdown_s_ = ramp_start_s_ = ramp_end_s_ = rest_s_ = 0;
  recover_duration_s_ = 0;
  hop_from_s_ = -1;
  hop_from_q_.setZero();
  hop_duration_s_ = 0;
  placed_s_ = 0;
  foot_unplaced_ = false;
  observer_dt_s_ = 0;
  ramp_from_index_ = 0;
  jump_energy_start_j_ = landing_energy_start_j_ = 0;
  force_window_.fill(0.0);
  force_window_filled_ = force_window_next_ = 0;
  stance_abort_ = false;
  stance_check_from_s_ = 0;
  park_from_q_.setZero();
  park_q_.setZero();
  park_move_s_ = park_still_s_ = 0;
  enter_passive();
  phase_entry_s_ = 0;
}

// ---- one tick -------------------------------------------------------------------

const Outputs& Executive::step(const Inputs& in) {
  ingest(in);
  FaultCode before = phase_ == Phase::kFault ? FaultCode::kNone : check_before();
  if (before == FaultCode::kNone) estimate();
  Event e = Event::kNone;
  if (before != FaultCode::kNone) {
    fault_ = before;
    e = Event::kFaultDetected;
  } else {
    e = (this->*kPhaseOps[static_cast<int>(phase_)].check_transition)();
    // The phase events that lead to Fault carry their own reason.
    if (e == Event::kLiftoffMissed) fault_ = FaultCode::kLiftoffNotDetected;
    if (e == Event::kTouchdownMissed) fault_ = FaultCode::kTouchdownNotDetected;
    if (e == Event::kStanceLost && phase_ != Phase::kThrust) fault_ = FaultCode::kStanceLost;
    if (e == Event::kStanceLost && phase_ == Phase::kThrust &&
        ++consecutive_aborts_ >= config_.thrust.max_consecutive_aborts) {
      fault_ = FaultCode::kStanceLost;
      e = Event::kFaultDetected;
    }
    if (e == Event::kLiftoff) consecutive_aborts_ = 0;
  }
  transition(e);
  (this->*kPhaseOps[static_cast<int>(phase_)].run)();
  if (phase_ != Phase::kFault) {
    const FaultCode after = check_after();
    if (after != FaultCode::kNone) {
      fault_ = after;
      transition(Event::kFaultDetected);
      run_fault();
    }
  }
  fill_outputs();
  first_tick_ = false;
  return out_;
}

void Executive::ingest(const Inputs& in) {
  prev_time_s_ = time_s_;
  time_s_ = in.time_s;
  dt_s_ = first_tick_ ? config_.tick_s : time_s_ - prev_time_s_;
  request_ = in.request;
  bus_v_ = in.bus_voltage_v;
  input_finite_ = finite(in.time_s) && finite(in.bus_voltage_v);
  for (int j = 0; j < 2; ++j) {
    const JointReading& r = in.joints[j];
    if (r.fresh) {
      input_finite_ = input_finite_ && finite(r.position_rad) && finite(r.velocity_rad_per_s) && finite(r.current_a);
      q_[j] = r.position_rad;
      accel_rad_per_s2_[j] = first_tick_ || stale_ticks_[j] > 0 || !(dt_s_ > 0) ? 0.0 : (r.velocity_rad_per_s - v_[j]) / dt_s_;
      v_[j] = r.velocity_rad_per_s;
      i_[j] = r.current_a;
      stale_ticks_[j] = 0;
    } else {
      // A missed reply: the joint carries on at its last speed; current held.
      ++stale_ticks_[j];
      q_[j] += v_[j] * config_.tick_s;
    }
  }
  if (request_ == Request::kStop && phase_ != Phase::kPassive && phase_ != Phase::kFault) stop_pending_ = true;
  if (request_ == Request::kStart && phase_ == Phase::kPassive) start_pending_ = true;
  if (request_ == Request::kStop) start_pending_ = false;
}

FaultCode Executive::check_before() const {
  const auto& s = config_.safety;
  if (!input_finite_) return FaultCode::kNonFiniteInput;
  if (!first_tick_ && !(dt_s_ > 0 && dt_s_ <= s.max_tick_gap_s)) return FaultCode::kTimeNotMonotonic;
  // In Passive the drives may be idle or unpowered and nothing holds the leg (it may
  // fold onto its end stops): only the inputs' sanity is checked there; the drive,
  // limit and estimator checks start with Settle. Refused tables fault the Start itself,
  // before Settle could send a command in the same tick.
  if (phase_ == Phase::kPassive) {
    if (start_pending_ && !tables_ok_) return FaultCode::kTableRefused;
    if (start_pending_ && !placement_ok_) return FaultCode::kStancePlacementRefused;
    return FaultCode::kNone;
  }
  for (int j = 0; j < 2; ++j)
    if (stale_ticks_[j] > s.max_stale_ticks) return FaultCode::kDriveStale;
  if (!tables_ok_) return FaultCode::kTableRefused;
  if (!placement_ok_) return FaultCode::kStancePlacementRefused;
  if (landing_refused_ && phase_ == Phase::kFlight) return FaultCode::kTableRefused;
  for (int j = 0; j < 2; ++j) {
    if (!model::within_position_limits(model_, j, q_[j], s.position_margin_rad)) return FaultCode::kPositionLimit;
    if (std::abs(v_[j]) > s.speed_limit_factor * model::speed_limit_rad_per_s(model_, j)) return FaultCode::kSpeedLimit;
    if (std::abs(i_[j]) > model::current_limit_a(model_, j) + s.current_margin_a) return FaultCode::kCurrentLimit;
  }
  if (bus_v_ < s.bus_voltage_range_v[0]) return FaultCode::kBusUnderVoltage;
  if (bus_v_ > s.bus_voltage_range_v[1]) return FaultCode::kBusOverVoltage;
  // Estimator health: the previous tick's estimate must be finite and on the guide.
  const double z = base_.base_height_m();
  if (!first_tick_ &&
      (!finite(z) || z < s.base_height_range_m[0] || z > s.base_height_range_m[1] || !observer_.residual().allFinite()))
    return FaultCode::kEstimatorUnhealthy;
  return FaultCode::kNone;
}

void Executive::estimate() {
  if (phase_ == Phase::kFlight) {
    base_.update_flight(time_s_, q_, v_);
    // The base estimator restarted the flight (the foot was still on the ground): the
    // apex, the touchdown window and the landing lookup follow the new lift-off.
    if (base_.liftoff_time_s() != out_.last_liftoff_time_s) plan_landing();
  } else {
    base_.update_stance(time_s_, q_, v_, stale_ticks_[0] == 0 && stale_ticks_[1] == 0);
  }
  // A missed reply holds the joint's speed: the momentum B v would then miss a tick of
  // acceleration (at 300 rad/s^2 on the knee the guide row lost 320 N and released a
  // thrust at 358 N). The observer waits for the next full reading and integrates the
  // whole span then; meanwhile the residual is held.
  observer_dt_s_ += dt_s_;
  if (stale_ticks_[0] == 0 && stale_ticks_[1] == 0) {
    observer_.update(base_.q(), base_.v(), i_, observer_dt_s_);
    observer_dt_s_ = 0;
  }
  if (base_.mode() == estimation::BaseMode::kStance) base_.note_stance_force(observer_.tick_mean_residual()[0]);
  {
    // cmd_ still holds the command of the last tick: what the drives applied until now.
    std::array<estimation::HeldCommand, 2> held;
    for (int j = 0; j < 2; ++j)
      held[j] = {cmd_[j].position_rad, cmd_[j].velocity_rad_per_s, cmd_[j].kp_nm_per_rad, cmd_[j].kd_nm_s_per_rad,
                 cmd_[j].torque_ff_nm};
    meter_.add(i_, q_, dt_s_, held);
  }

  // Normal force: in stance the guide's row gives f_z without inverting the leg's
  // Jacobian (singular at full extension, where the thrust ends); in flight that row
  // carries no information (the CoM is ballistic by construction), the joint rows do.
  const double fz = base_.mode() == estimation::BaseMode::kStance ? observer_.normal_force_from_guide_row_n()
                                                                 : observer_.force_from_joint_rows_n()[1];
  out_.normal_force_n = fz;
  force_window_[force_window_next_] = fz;
  force_window_next_ = (force_window_next_ + 1) % force_window_ticks_;
  force_window_filled_ = std::min(force_window_filled_ + 1, force_window_ticks_);
  bool touchdown_gate = false, liftoff_gate = false;
  if (phase_ == Phase::kThrust) {
    liftoff_gate = table_index() >= liftoff_window_from_index_;
  } else if (phase_ == Phase::kFlight) {
    touchdown_gate = time_s_ >= earliest_touchdown_s_ && base_.tip_height_m() < config_.flight.touchdown_tip_height_m;
  }
  edge_ = detector_.update(fz, touchdown_gate, liftoff_gate);
}

FaultCode Executive::check_after() const {
  for (int j = 0; j < 2; ++j) {
    const JointCommand& c = cmd_[j];
    if (!finite(c.position_rad) || !finite(c.velocity_rad_per_s) || !finite(c.kp_nm_per_rad) ||
        !finite(c.kd_nm_s_per_rad) || !finite(c.torque_ff_nm))
      return FaultCode::kNonFiniteCommand;
    if (c.kp_nm_per_rad < 0 || c.kp_nm_per_rad > config_.safety.max_kp_nm_per_rad || c.kd_nm_s_per_rad < 0 ||
        c.kd_nm_s_per_rad > config_.safety.max_kd_nm_s_per_rad ||
        std::abs(c.torque_ff_nm) > model::torque_limit_nm(model_, j) ||
        !model::within_position_limits(model_, j, c.position_rad) ||
        std::abs(c.velocity_rad_per_s) > model::speed_limit_rad_per_s(model_, j) * config_.safety.speed_limit_factor)
      return FaultCode::kCommandOutOfRange;
  }
  return FaultCode::kNone;
}

void Executive::transition(Event e) {
  last_event_ = e;
  const Phase next = next_phase(phase_, e);
  if (next == phase_) return;
  (this->*kPhaseOps[static_cast<int>(phase_)].on_exit)();
  phase_ = next;
  phase_entry_s_ = time_s_;
  (this->*kPhaseOps[static_cast<int>(phase_)].on_enter)();
}

void Executive::fill_outputs() {
  out_.joints = cmd_;
  out_.phase = phase_;
  out_.fault = fault_;
  out_.contact = detector_.contact();
  out_.base_height_m = base_.base_height_m();
  out_.base_velocity_mps = base_.base_velocity_mps();
  out_.tip_height_m = base_.tip_height_m();
  out_.regen_energy_j = meter_.total_j();
  if (phase_ == Phase::kThrust || phase_ == Phase::kFlight || phase_ == Phase::kTouchdown ||
      phase_ == Phase::kBraking) {
    out_.jump_regen_energy_j = meter_.total_j() - jump_energy_start_j_;
    if (phase_ == Phase::kTouchdown || phase_ == Phase::kBraking)
      out_.landing_regen_energy_j = meter_.total_j() - landing_energy_start_j_;
  }
}

// ---- helpers --------------------------------------------------------------------

bool Executive::ground_force_lost() const {
  if (force_window_filled_ < force_window_ticks_) return false;
  double sum = 0;
  for (int k = 0; k < force_window_ticks_; ++k) sum += force_window_[k];
  return sum / force_window_ticks_ < config_.thrust.stance_min_force_n;
}

void Executive::damped(const Pair& kd) {
  // kp = 0: the set point is inert; kept at the joint (inside its limits for the
  // command check, a folded leg may rest beyond them).
  for (int j = 0; j < 2; ++j) {
    const model::JointConfig& lim = model_.config.joints[j];
    cmd_[j] = JointCommand{std::clamp(q_[j], lim.position_min_rad, lim.position_max_rad), 0.0, 0.0, kd[j], 0.0};
  }
}

Vec2 Executive::stance_hold_torque(const Vec2& q) {
  // Statics with the tip on the ground: 0 = tau + J^T f - G. The guide's row (tau_0 = 0,
  // J's base column (0, 1)) gives f_z = G_0; with f_x = 0, tau_j = G_j - J_zj f_z.
  model::compute_dynamics_terms<double>(model_, Vec3(0.0, q[0], q[1]), Vec3::Zero(), data_);
  const double fz = data_.h[0];
  return {data_.h[1] - data_.kin.J_tip(1, 1) * fz, data_.h[2] - data_.kin.J_tip(1, 2) * fz};
}

void Executive::move_to_start(const Vec2& from, double elapsed_s, double duration_s, const Gains& g) {
  double s, ds;
  min_jerk(elapsed_s, duration_s, s, ds);
  const Vec2 q = from + s * (start_q_ - from);
  const Vec2 v = ds * (start_q_ - from);
  const Vec2 ff = stance_hold_torque(q);
  for (int j = 0; j < 2; ++j) cmd_[j] = JointCommand{q[j], v[j], g.kp_nm_per_rad[j], g.kd_nm_s_per_rad[j], ff[j]};
}

double Executive::min_jerk_within_speed_guard_s(int j, double dq_rad) const {
  return 1.875 * dq_rad / (config_.thrust.speed_guard_fraction * model::speed_limit_rad_per_s(model_, j));
}

bool Executive::joints_still() const {
  return std::abs(v_[0]) < config_.braking.rest_speed_rad_per_s && std::abs(v_[1]) < config_.braking.rest_speed_rad_per_s;
}

bool Executive::foot_at_plan_stance() const {
  return std::abs(trajectories::tip_x_from_hip_m(model_, q_.data()) - start_tip_x_m_) <=
         config_.foot_placement.tolerance_m;
}

double Executive::thrust_feedforward(const trajectories::ThrustSample& s, int j) const {
  const double ff = config_.thrust.feedforward == ThrustFeedforward::kPlanCurrent
                        ? model::drive_reported_torque_nm(model_, j, s.iq_a[j])
                        : s.tau_ff_nm[j];
  // The plan's peak current (50 A) is 112.5 Nm at the drive, a hair above the joint's
  // 112 Nm limit; the drive's own clamp makes the difference moot.
  const double lim = model::torque_limit_nm(model_, j);
  return std::clamp(ff, -lim, lim);
}

int Executive::table_index() const {
  const long k = std::lround((time_s_ - thrust_start_s_) / thrust_.dt_s);
  return static_cast<int>(std::clamp<long>(k, 0, thrust_.num_samples - 1));
}

// ---- phases ---------------------------------------------------------------------

void Executive::enter_passive() {
  fault_ = FaultCode::kNone;
  stop_pending_ = false;
  landing_refused_ = false;
  consecutive_aborts_ = 0;
  detector_.reset(true);
  observer_.reset();
  force_window_filled_ = 0;
  damped(config_.passive_damping_nm_s_per_rad);
}
void Executive::run_passive() { damped(config_.passive_damping_nm_s_per_rad); }
// Settle moves from the pose it reads at entry: a Start that comes before both drives
// have answered (the firmware asks at its first tick) waits for a fresh reading of both,
// else the leg would be driven from a pose nobody measured.
Event Executive::check_passive() {
  return start_pending_ && stale_ticks_[0] == 0 && stale_ticks_[1] == 0 ? Event::kStart : Event::kNone;
}

void Executive::enter_settle() {
  start_pending_ = false;
  begin_move_to_start();
}
void Executive::run_settle() { move_then_hop(config_.settle.duration_s); }
Event Executive::check_settle() {
  if (stop_pending_) return Event::kStop;
  return place_foot(elapsed() >= config_.settle.duration_s + config_.settle.hold_s, Event::kSettled);
}

void Executive::enter_stance() {}
void Executive::run_stance() { move_to_start(start_q_, 0.0, 1.0, config_.settle.gains); }
Event Executive::check_stance() {
  if (stop_pending_) return Event::kStop;
  if (request_ == Request::kJump) return Event::kJump;
  if (config_.stance.mode == StanceMode::kCyclic && elapsed() >= config_.stance.dwell_s) return Event::kDwellElapsed;
  return Event::kNone;
}

void Executive::enter_thrust() {
  ++out_.jump_index;
  stance_abort_ = false;
  thrust_start_s_ = time_s_;
  const bool placed = foot_at_plan_stance() && !foot_unplaced_;
  stance_check_from_s_ = time_s_ + (placed ? 0.0 : config_.thrust.stance_check_replaced_from_s);
  start_error_ = q_ - start_q_;
  jump_energy_start_j_ = meter_.total_j();
  out_.jump_regen_energy_j = 0;
  out_.landing_regen_energy_j = 0;
}
void Executive::run_thrust() {
  // The command is held over the coming tick: the plan is sampled at the tick's middle
  // (linear between samples), so the held set point neither lags nor leads on average.
  // Sampled at the tick's start it lags half a tick: at 20 rad/s and 3000 Nm/rad that is
  // a 30 Nm brake on the thrust.
  const double k = std::clamp((time_s_ + 0.5 * config_.tick_s - thrust_start_s_) / thrust_.dt_s, 0.0,
                              static_cast<double>(thrust_.num_samples - 1));
  const int k0 = std::min(static_cast<int>(k), thrust_.num_samples - 1);
  const int k1 = std::min(k0 + 1, thrust_.num_samples - 1);
  const double w = k - k0;
  const trajectories::ThrustSample& a = thrust_.samples[k0];
  const trajectories::ThrustSample& b = thrust_.samples[k1];
  const Gains& g = config_.thrust.gains;
  double fade, dfade;  // the start error's share of the set point: 1 -> 0
  min_jerk(time_s_ + 0.5 * config_.tick_s - thrust_start_s_, config_.thrust.start_blend_s, fade, dfade);
  for (int j = 0; j < 2; ++j) {
    auto mix = [w](double x, double y) { return w == 0.0 ? x : x + w * (y - x); };
    cmd_[j] = JointCommand{mix(a.q_rad[j], b.q_rad[j]) + (1.0 - fade) * start_error_[j],
                           mix(a.v_rad_per_s[j], b.v_rad_per_s[j]) - dfade * start_error_[j],
                           g.kp_nm_per_rad[j], g.kd_nm_s_per_rad[j], mix(thrust_feedforward(a, j), thrust_feedforward(b, j))};
    guard_speed(j);
  }
}

void Executive::guard_speed(int j) {
  // Above the guard speed, the parts of the command that drive the joint faster (the
  // feed-forward, and the set point's lead over the joint at the coming tick's middle)
  // taper linearly to zero at the rating; the damping about the plan's speed stays.
  // A leg that lags the plan (heavier, more friction, the current at its clamp) would
  // otherwise catch up at the rating plus 2 rad/s, pulled by 3000 Nm/rad.
  const double rated = model::speed_limit_rad_per_s(model_, j), guard = config_.thrust.speed_guard_fraction * rated;
  // The command is held for the coming tick while the joint accelerates on: judged at
  // the speed it will have at the tick's end (the last tick's acceleration carried on),
  // the taper reaches zero before the rating is crossed, not one tick after (a heavier
  // leg's knee reached 20.002 rad/s just after a lift-off, when the ground force went).
  const double speed = std::max(std::abs(v_[j]), std::abs(v_[j] + accel_rad_per_s2_[j] * config_.tick_s));
  if (speed <= guard) return;
  const double taper = std::max(0.0, (rated - speed) / (rated - guard));
  JointCommand& c = cmd_[j];
  if (c.torque_ff_nm * v_[j] > 0) c.torque_ff_nm *= taper;
  const double q_mid = q_[j] + 0.5 * config_.tick_s * v_[j];
  if ((c.position_rad - q_mid) * v_[j] > 0) {
    const model::JointConfig& lim = model_.config.joints[j];
    c.position_rad = std::clamp(q_mid + taper * (c.position_rad - q_mid), lim.position_min_rad, lim.position_max_rad);
  }
}
Event Executive::check_thrust() {
  if (edge_ == estimation::ContactEdge::kLiftoff) return Event::kLiftoff;
  // The stance check, until the lift-off window opens (from there the force falls by
  // plan): a foot the plan believes loaded carries less than the noise allows. Played on,
  // the table drives a leg whose foot is off the ground as if it stood (a leg lighter
  // than the plan's, a stance the landing left elsewhere: the foot hopped 2 cm, 8 cm
  // aside, with the working tree's landing table of 15 Dec paired with the 6eed164 thrust).
  if (time_s_ >= stance_check_from_s_ && table_index() < liftoff_window_from_index_ && ground_force_lost())
    return Event::kStanceLost;
  // A late lift-off is normal at the current limit (the leg then lags the plan: 40 ms
  // after a landing that left the tip 18 cm aside); the table's flight part plays on
  // meanwhile. Still on the ground at the table's apex sample: something is wrong.
  return table_index() >= thrust_.num_samples - 1 ? Event::kLiftoffMissed : Event::kNone;
}
void Executive::enter_flight() {
  base_.start_flight(time_s_, config_.estimation.contact.release_n);  // back-dated to the force's end
  plan_landing();
}

void Executive::plan_landing() {
  out_.last_liftoff_time_s = base_.liftoff_time_s();
  // The impact velocity depends on the landing pose (it sets the CoM height at
  // touchdown) and the pose on the velocity: two passes from the table's last pose.
  const trajectories::ThrustSample& last = thrust_.samples[thrust_.num_samples - 1];
  Vec2 pose = sample_q(last);
  landing_refused_ = false;
  for (int pass = 0; pass < 2; ++pass) {
    prediction_ = base_.predict(pose);
    if (landing_mode_ == LandingMode::kBaseline) {
      landing_ = landing_table_.baseline;
    } else {
      const auto& t = landing_table_;
      double v = prediction_.impact_velocity_mps;
      if (t.num_entries > 0) {
        const double lo = t.entries[0].impact_velocity_mps, hi = t.entries[t.num_entries - 1].impact_velocity_mps;
        const double clamp = config_.flight.impact_velocity_clamp_mps;
        if (v < lo && v >= lo - clamp) v = lo;
        if (v > hi && v <= hi + clamp) v = hi;
      }
      trajectories::LandingGains g{};
      if (trajectories::lookup_landing(t, model::leg_config_hash(model_.config), v, g) ==
          trajectories::LandingLookup::kOk) {
        landing_ = g;
      } else {
        landing_ = t.baseline;  // held for the one tick until the check latches the fault
        landing_refused_ = true;
      }
    }
    pose = Vec2(landing_.q_landing_rad[0], landing_.q_landing_rad[1]);
  }
  out_.predicted_apex_time_s = prediction_.apex_time_s;
  out_.predicted_apex_com_height_m = prediction_.apex_com_height_m;
  out_.predicted_touchdown_time_s = prediction_.touchdown_time_s;
  out_.predicted_impact_velocity_mps = prediction_.impact_velocity_mps;
  earliest_touchdown_s_ = prediction_.touchdown_time_s - config_.flight.touchdown_window_s;
  // The table plays to its end (the apex), then the ramp to the landing starts. The ramp
  // lasts at least what keeps every joint below the speed guard (the min-jerk's peak
  // speed is 1.875 |dq| / T); when the table's end leaves less than that before the
  // earliest touchdown (a jump lower than the plan), the ramp starts earlier, from the
  // table's sample there (a 0.05 s ramp of 2 rad asked 75 rad/s: speed fault in flight).
  // It lasts at least what keeps the min-jerk's peak acceleration (10/sqrt(3) |dq| / T^2)
  // within flight.ramp_max_acceleration_rad_per_s2: the stiff gains track the ramp only
  // while the drives can deliver its torque (a 0.1 s ramp of 1 rad asked 565 rad/s^2; the
  // current clamped, the hip overshot the landing pose by 0.2 rad at 8 rad/s and the soft
  // landing gains let it fold on to the end stop: apex_0p10).
  double ramp_s = config_.flight.min_ramp_s;
  for (int j = 0; j < 2; ++j) {
    const double dq = std::abs(landing_.q_landing_rad[j] - last.q_rad[j]);
    ramp_s = std::max(ramp_s, min_jerk_within_speed_guard_s(j, dq));
    ramp_s = std::max(ramp_s, std::sqrt(10.0 / std::sqrt(3.0) * dq / config_.flight.ramp_max_acceleration_rad_per_s2));
  }
  const double table_end_s = thrust_start_s_ + (thrust_.num_samples - 1) * thrust_.dt_s;
  const double ramp_end_wanted_s = earliest_touchdown_s_ - config_.flight.ramp_margin_s;
  ramp_start_s_ = std::max(time_s_, std::min(table_end_s, ramp_end_wanted_s - ramp_s));
  ramp_end_s_ = std::max(ramp_end_wanted_s, ramp_start_s_ + ramp_s);
  ramp_from_index_ = static_cast<int>(
      std::clamp<long>(std::lround((ramp_start_s_ - thrust_start_s_) / thrust_.dt_s), 0, thrust_.num_samples - 1));
}
void Executive::run_flight() {
  if (time_s_ + 0.5 * config_.tick_s < ramp_start_s_) {
    run_thrust();
    return;
  }
  const trajectories::ThrustSample& from = thrust_.samples[ramp_from_index_];
  const Gains& g = config_.thrust.gains;
  double s, ds;
  min_jerk(time_s_ + 0.5 * config_.tick_s - ramp_start_s_, ramp_end_s_ - ramp_start_s_, s, ds);
  // The set point ramps to the landing pose under the thrust's stiff gains, and the
  // landing impedance takes over only once it is there. In flight a pose at rest needs
  // no joint torque (the whole leg falls freely), so the gain change moves nothing. Ramped
  // together with the set point, the landing's soft gains (18-27 Nm/rad against ~0.2
  // kg m^2: a period of ~0.6 s) left the hip 0.15 rad short at touchdown and the foot
  // 9 cm from the landing table's tip x, where the stance then stayed.
  const bool arrived = time_s_ + 0.5 * config_.tick_s >= ramp_end_s_;
  for (int j = 0; j < 2; ++j) {
    const double dq = landing_.q_landing_rad[j] - from.q_rad[j];
    const double ff0 = thrust_feedforward(from, j);
    cmd_[j] = JointCommand{from.q_rad[j] + s * dq, ds * dq, arrived ? landing_.kp_nm_per_rad[j] : g.kp_nm_per_rad[j],
                           arrived ? landing_.kd_nm_s_per_rad[j] : g.kd_nm_s_per_rad[j], (1.0 - s) * ff0};
  }
}
Event Executive::check_flight() {
  if (edge_ == estimation::ContactEdge::kTouchdown) return Event::kTouchdown;
  return time_s_ > prediction_.touchdown_time_s + config_.flight.touchdown_timeout_s ? Event::kTouchdownMissed
                                                                                     : Event::kNone;
}

void Executive::enter_touchdown() {
  out_.last_touchdown_time_s = time_s_;
  landing_energy_start_j_ = meter_.total_j();
  // The base estimate switches from ballistic to kinematic: the momentum steps, so the
  // observer restarts there instead of reporting that step as a force.
  observer_.reset();
  force_window_filled_ = 0;
  detector_.reset(true);
}
void Executive::run_landing_impedance() {
  const auto& b = config_.braking;
  for (int j = 0; j < 2; ++j) {
    // The soft stop: depth into the zone next to the nearer end stop, outward positive.
    const model::JointConfig& lim = model_.config.joints[j];
    const double out_sign = q_[j] >= 0.5 * (lim.position_min_rad + lim.position_max_rad) ? 1.0 : -1.0;
    const double edge = (out_sign > 0 ? lim.position_max_rad : -lim.position_min_rad) - config_.safety.position_margin_rad -
                        b.soft_stop_zone_rad;
    const double depth = out_sign * q_[j] - edge, speed_out = out_sign * v_[j];
    double ff = 0;
    if (depth > 0 && speed_out > 0) {
      const double tmax = model::torque_limit_nm(model_, j);
      ff = -out_sign * std::min(tmax, b.soft_stop_kp_nm_per_rad[j] * depth + b.soft_stop_kd_nm_s_per_rad[j] * speed_out);
    }
    cmd_[j] = JointCommand{landing_.q_landing_rad[j], 0.0, landing_.kp_nm_per_rad[j], landing_.kd_nm_s_per_rad[j], ff};
  }
}
Event Executive::check_touchdown() { return Event::kTouchdownDone; }

void Executive::enter_braking() {
  rest_s_ = 0;
  if (last_event_ == Event::kStanceLost) {
    // The thrust's abort: the landing impedance (the table's fixed baseline gains, no
    // feed-forward) about the pose where the leg is; the foot, if off, drops back on its
    // few mm. Then Recover and the next jump; Fault if the force is not back (below).
    stance_abort_ = true;
    ++out_.thrust_aborts;
    const trajectories::LandingGains& b = landing_table_.baseline;
    landing_ = trajectories::LandingGains{{q_[0], q_[1]}, {b.kp_nm_per_rad[0], b.kp_nm_per_rad[1]},
                                          {b.kd_nm_s_per_rad[0], b.kd_nm_s_per_rad[1]}};
    landing_energy_start_j_ = meter_.total_j();
  }
}
Event Executive::check_braking() {
  // After an abort the foot must be back on the ground by the time braking could end.
  if (stance_abort_ && elapsed() >= config_.braking.min_duration_s && ground_force_lost()) return Event::kStanceLost;
  rest_s_ = joints_still() ? rest_s_ + dt_s_ : 0.0;
  if (elapsed() >= config_.braking.min_duration_s && rest_s_ >= config_.braking.rest_hold_s) return Event::kAtRest;
  return elapsed() >= config_.braking.max_duration_s ? Event::kBrakingTimeout : Event::kNone;
}
void Executive::exit_braking() {
  out_.jump_regen_energy_j = meter_.total_j() - jump_energy_start_j_;
  out_.landing_regen_energy_j = meter_.total_j() - landing_energy_start_j_;
  if (last_event_ != Event::kFaultDetected && !stance_abort_) ++out_.jumps_completed;
}

void Executive::enter_recover() {
  begin_move_to_start();
  recover_duration_s_ = std::max(config_.recover.duration_s, unloading_duration_s(move_from_q_, start_q_));
}
void Executive::run_recover() { move_then_hop(recover_duration_s_); }
Event Executive::check_recover() {
  return place_foot(elapsed() >= recover_duration_s_ + config_.recover.hold_s, Event::kRecovered);
}

void Executive::begin_move_to_start() {
  move_from_q_ = q_;
  hop_from_s_ = -1;
  placed_s_ = 0;
}
void Executive::move_then_hop(double move_s) {
  const double t = elapsed() + 0.5 * config_.tick_s;
  if (hop_from_s_ < 0)
    move_to_start(move_from_q_, t, move_s, config_.settle.gains);
  else  // the hop: stiff enough to lift the foot across, as the thrust's start blend does
    move_to_start(hop_from_q_, t - hop_from_s_, hop_duration_s_, config_.thrust.gains);
}
Event Executive::place_foot(bool move_held, Event placed_event) {
  const auto& f = config_.foot_placement;
  const double t = elapsed();
  if (hop_from_s_ < 0) {
    if (!move_held) return Event::kNone;
    foot_unplaced_ = !foot_at_plan_stance();
    // No hop while a Stop waits: Stance honours it, and the hop prepares a jump.
    if (!foot_unplaced_ || stop_pending_) return placed_event;
    // The stuck foot kept the joints off the start pose: hop the foot across.
    hop_from_s_ = t;
    hop_from_q_ = q_;
    // The minimum jerk's set point peaks at 1.875 |dq| / T: a far hop takes longer, so no
    // joint is asked above the speed guard's fraction of its rating.
    hop_duration_s_ = f.hop_blend_s;
    for (int j = 0; j < 2; ++j)
      hop_duration_s_ = std::max(hop_duration_s_, min_jerk_within_speed_guard_s(j, std::abs(start_q_[j] - q_[j])));
    ++out_.foot_hops;
    return Event::kNone;
  }
  const double since = t - hop_from_s_;
  const bool placed = since >= hop_duration_s_ && foot_at_plan_stance() && !ground_force_lost() && joints_still();
  placed_s_ = placed ? placed_s_ + dt_s_ : 0.0;
  if (placed && placed_s_ >= f.hold_s) {
    foot_unplaced_ = false;
    return placed_event;
  }
  if (since < std::max(f.timeout_s, hop_duration_s_ + f.hold_s)) return Event::kNone;
  // Timed out (foot_unplaced_ stays set): a foot still without ground force is not
  // understood, as after a thrust's abort.
  ++out_.foot_placement_timeouts;
  return ground_force_lost() ? Event::kStanceLost : placed_event;
}

double Executive::unloading_duration_s(const Vec2& from, const Vec2& to) {
  // With the tip on the ground the CoM's height above it is h(q); along the minimum-jerk
  // path q(x) = from + s(x) dq, x = t / T, its acceleration is (J_h dq s'' + dq' H dq s'^2) / T^2
  // (J_h, H: gradient and Hessian of h). The foot carries M (g + a_com): the shortest T
  // keeps a_com >= -max_unloading g. The path's largest downward acceleration at T = 1 s
  // from 33 samples (the min-jerk s'' and s'^2 are smooth quartics: 1/32 resolves them).
  const Vec2 dq = to - from;
  double worst = 0;  // largest downward CoM acceleration at T = 1 s [m/s^2]
  constexpr int kSamples = 32;
  for (int i = 0; i <= kSamples; ++i) {
    const MinJerkPoint p = min_jerk_unit(static_cast<double>(i) / kSamples);
    const double dds = p.d2s_dx2;
    const Vec2 q = from + p.s * dq;
    const Vec2 v = p.ds_dx * dq;
    model::forward_kinematics<double>(model_, Vec3(0.0, q[0], q[1]), Vec3(0.0, v[0], v[1]), data_.kin);
    const auto& k = data_.kin;
    const double a = (k.J_com(1, 1) - k.J_tip(1, 1)) * dq[0] * dds + (k.J_com(1, 2) - k.J_tip(1, 2)) * dq[1] * dds +
                     (k.Jdot_v_com[1] - k.Jdot_v_tip[1]);
    worst = std::max(worst, -a);
  }
  return std::sqrt(worst / (config_.recover.max_unloading * model_.gravity_mps2));
}

void Executive::enter_fault() { damped(config_.fault_damping_nm_s_per_rad); }
void Executive::run_fault() { damped(config_.fault_damping_nm_s_per_rad); }
Event Executive::check_fault() { return request_ == Request::kReset ? Event::kReset : Event::kNone; }

}  // namespace springbok::fsm
