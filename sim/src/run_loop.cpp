// The tick loop of one run (docs/sim.md): the integrator runs from tick to tick, stops
// at every root for its event, and at each tick the sensors are read, the controller
// commands, the contact is resolved against the new command and the log gets a row.
#include "run_loop.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "springbok/model/battery.hpp"

namespace springbok::sim::detail {

using model::Vec2;

RunLoop::RunLoop(LegDynamics& dynamics, OdeIntegrator& integrator, Controller& controller, const RunOptions& options)
    : s_(dynamics), integ_(integrator), controller_(controller), options_(options), sensors_(dynamics.cfg.sensors, dynamics.tick_s) {}

void RunLoop::make_row(double t, int event_index) {
  if (!options_.record_log) return;
  Eval ev;
  s_.evaluate(integ_.y(), ev);
  LogRow row;
  row.time_s = t;
  row.phase = s_.phase;
  const LegState st = state();
  row.q = st.q;
  row.v = st.v;
  row.command = s_.cmd;
  row.iq_a = ev.iq;
  row.joint_torque_nm = ev.tau;
  row.measured_q_rad = readings_.position_rad;
  row.measured_v_rad_per_s = readings_.velocity_rad_per_s;
  row.measured_iq_a = readings_.current_a;
  row.contact_force_n = ev.f;
  row.tip_m = ev.tip;
  row.battery_power_w = ev.p_batt;
  const model::BusState bus = model::bus_state(s_.m.config.battery, ev.p_batt);
  row.bus_voltage_v = bus.voltage_v;
  row.bus_current_a = bus.current_a;
  row.mechanical_energy_j = mechanical_energy(s_.m, st);
  row.energy = LegDynamics::ledger(integ_.y(), discrete_);
  row.event = event_index;
  r_.log.push_back(row);
}

void RunLoop::read_sensors(double t) {
  s_.evaluate(integ_.y(), e_);
  const LegState st = state();
  const double bus_v = model::bus_state(s_.m.config.battery, e_.p_batt).voltage_v;
  readings_ = sensors_.read(t, {st.q[1], st.q[2]}, e_.iq, bus_v);
}

void RunLoop::track() {
  Eval ev;
  s_.evaluate(integ_.y(), ev);
  r_.peak_normal_force_n = std::max(r_.peak_normal_force_n, ev.f.y());
  r_.max_abs_iq_a = std::max({r_.max_abs_iq_a, std::abs(ev.iq[0]), std::abs(ev.iq[1])});
}

Event& RunLoop::add_event(double t, EventKind kind, Phase before, const LegState& st) {
  Event ev;
  ev.time_s = t;
  ev.kind = kind;
  ev.phase_before = before;
  ev.phase_after = s_.phase;
  ev.q = st.q;
  ev.v_minus = st.v;
  ev.v_plus = st.v;
  r_.events.push_back(ev);
  return r_.events.back();
}

RunResult RunLoop::run(const LegState& initial, double duration_s) {
  const model::Model& m = s_.m;
  const double rate_hz = s_.cfg.control_rate_hz;
  s_.rhs_evals = s_.root_evals = 0;
  std::fill(integ_.y(), integ_.y() + kNy, 0.0);
  s_.touchdown_root_depth_m = 0;
  set_state(initial);
  s_.cmd = JointCommands{};
  if (options_.record_log) r_.log.reserve(static_cast<std::size_t>(duration_s * rate_hz) + 64);

  // Initial phase from the tip height.
  if (options_.base_clamped) {
    // The tip must be out of the ground's reach for any joint angles: the hip higher
    // than the straight leg (the clamped phase watches no contact).
    if (!(initial.q[0] - s_.cfg.ground_height_m > m.leg_length_m()))
      throw std::invalid_argument("base_clamped run: the hip must be more than the leg length (" +
                                  std::to_string(m.leg_length_m()) + " m) above the ground, got " +
                                  std::to_string(initial.q[0] - s_.cfg.ground_height_m) + " m");
    s_.phase = Phase::kClamped;
    LegState st = initial;
    st.v[0] = 0.0;
    set_state(st);
  } else {
    model::Kinematics k;
    model::forward_kinematics<double>(m, initial.q, initial.v, k);
    if (k.tip.y() > s_.cfg.ground_height_m) {
      s_.phase = Phase::kFlight;
    } else if (s_.cfg.contact.model == ContactModel::kCompliant) {
      s_.phase = Phase::kCompliant;
    } else {
      s_.phase = Phase::kStick;
      s_.anchor = Vec2(k.tip.x(), s_.cfg.ground_height_m);
      LegState st = initial;
      discrete_.projection_loss_j += s_.project(st);
      set_state(st);
    }
  }
  r_.initial_mechanical_energy_j = mechanical_energy(m, initial);
  {
    const LegState st = state();
    sensors_.reset({st.q[1], st.q[2]});
  }

  auto restart = [&](double t, double t_stop, bool event) {
    integ_.restart(t, t_stop, event);
    ++r_.stats.reinits;
  };

  // Tick 0: first readings (drives idle), first command.
  read_sensors(0.0);
  controller_.observe_events(r_.events);
  s_.cmd = controller_.step(readings_);
  resolve_contact(0.0, s_.phase, EventKind::kSlip);  // the first command may already lift or slide the tip
  make_row(0.0, -1);
  double t = 0.0;
  long tick = 0;
  const long n_ticks = static_cast<long>(std::llround(duration_s * rate_hz));
  double settle_time = 0;
  restart(0.0, 1.0 / rate_hz, true);
  bool running = n_ticks > 0;
  track();
  while (running) {
    const double t_next = static_cast<double>(tick + 1) / rate_hz;
    long steps = 0;
    while (true) {
      // Landing exactly on an event at the tick (to below a femtosecond) counts as the tick.
      if (t_next - t <= 1e-15 * std::max(1.0, t_next)) break;
      const StepOutcome outcome = integ_.step(t_next, t);
      if (outcome == StepOutcome::kFailure) {
        r_.termination = Termination::kIntegratorFailure;
        r_.message = integ_.last_error();
        running = false;
        break;
      }
      track();
      ++r_.stats.steps;
      if (++steps > s_.cfg.integrator.max_steps_per_tick) {
        r_.termination = Termination::kIntegratorFailure;
        r_.message = "more than max_steps_per_tick steps in one tick at t = " + std::to_string(t);
        running = false;
        break;
      }
      if (outcome == StepOutcome::kRoot) {
        if (!handle_roots(t)) {
          running = false;
          break;
        }
        restart(t, t_next, true);
        continue;
      }
      if (outcome == StepOutcome::kStopTime || t >= t_next) break;
    }
    if (!running) break;
    t = t_next;
    ++tick;
    bool jumped = false, state_jumped = false;
    if (s_.drift_exceeds(state())) {
      LegState st = state();
      discrete_.projection_loss_j += s_.project(st);
      set_state(st);
      ++r_.stats.projections;
      jumped = state_jumped = true;
    }
    read_sensors(t);
    controller_.observe_events(r_.events);
    const JointCommands next = controller_.step(readings_);
    if (!(next == s_.cmd)) jumped = true;  // the right-hand side jumps: restart the multistep method
    s_.cmd = next;
    // The new command makes the contact force jump at the tick, which no root can see
    // (roots find sign changes inside a segment): a stance whose normal force now pulls
    // lifts off here, a stick now outside the cone slips.
    const std::size_t events_before_command = r_.events.size();
    resolve_contact(t, s_.phase, EventKind::kSlip);
    if (r_.events.size() != events_before_command) jumped = state_jumped = true;
    make_row(t, -1);
    const LegState st = state();
    if (s_.phase == Phase::kStick && st.v.cwiseAbs().maxCoeff() < s_.cfg.settle_velocity_threshold_si)
      settle_time += s_.tick_s;
    else
      settle_time = 0;
    r_.settled = settle_time >= s_.cfg.settle_duration_s - 1e-12;
    if (tick >= n_ticks) {
      r_.termination = Termination::kDuration;
      break;
    }
    if (r_.settled && options_.stop_when_settled) {
      r_.termination = Termination::kSettled;
      break;
    }
    if (controller_.finished()) {
      r_.termination = Termination::kControllerFinished;
      break;
    }
    if (jumped) {
      restart(t, static_cast<double>(tick + 1) / rate_hz, state_jumped);
    } else {
      integ_.set_stop_time(static_cast<double>(tick + 1) / rate_hz);
    }
  }
  if (r_.termination != Termination::kIntegratorFailure && options_.record_log &&
      (r_.log.empty() || r_.log.back().time_s != t))
    make_row(t, -1);
  r_.stats.rhs_evals = s_.rhs_evals;
  r_.stats.root_evals = s_.root_evals;
  r_.end_time_s = t;
  r_.final_state = state();
  r_.final_phase = s_.phase;
  r_.energy = LegDynamics::ledger(integ_.y(), discrete_);
  r_.final_mechanical_energy_j = mechanical_energy(m, r_.final_state);
  return std::move(r_);
}

}  // namespace springbok::sim::detail
