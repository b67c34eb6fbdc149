#include "springbok/sim/cyclic.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iterator>
#include <ostream>

#include "springbok/fsm/transitions.hpp"
#include "springbok/model/actuator.hpp"

namespace springbok::sim {

namespace {

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// The ledger's regen at the first log row of event `index` (rows before and after an
/// event carry the same integrals).
double regen_at_event(const RunResult& r, int index) {
  for (const LogRow& w : r.log)
    if (w.event == index) return w.energy.regen_j;
  return 0.0;
}

}  // namespace

CyclicResult run_cyclic(const model::LegConfig& plant_leg, const SimConfig& sim_config, const model::LegConfig& nominal_leg,
                        const fsm::ExecutiveConfig& executive_config, const trajectories::ThrustTable& thrust,
                        const trajectories::LandingTable& landing, const CyclicSpec& spec) {
  const auto wall_start = std::chrono::steady_clock::now();
  const double cpu_start = thread_cpu_s();
  CyclicResult res;
  res.landing = spec.landing == fsm::LandingMode::kOptimized ? "optimized" : "baseline";
  if (thrust.num_samples < 1) throw std::invalid_argument("cyclic: the thrust table '" + std::string(thrust.name) + "' is empty");

  LegSimulator simulator(plant_leg, sim_config);
  const model::Model& m = simulator.model();
  fsm::ExecutiveConfig ecfg = executive_config;
  ecfg.stance.mode = fsm::StanceMode::kCyclic;
  const model::Model nominal = model::Model::from_config(nominal_leg);
  fsm::Executive executive(nominal, ecfg, thrust, landing, spec.landing);

  // At rest, standing on the real ground in the table's start pose (1 nm into the
  // ground: the simulator then starts in stance and projects onto the contact).
  LegState initial;
  initial.q = model::Vec3(0.0, thrust.samples[0].q_rad[0], thrust.samples[0].q_rad[1]);
  {
    model::Kinematics k;
    model::forward_kinematics<double>(m, initial.q, initial.v, k);
    initial.q[0] = sim_config.ground_height_m - k.tip.y() - 1e-9;
  }

  // Longest plausible run: every phase at its time-out, plus 2 s.
  const double table_s = thrust.num_samples * thrust.dt_s;
  const double per_jump_s = table_s + 1.0 + ecfg.flight.touchdown_timeout_s + ecfg.braking.max_duration_s +
                            ecfg.recover.duration_s + ecfg.recover.hold_s + ecfg.stance.dwell_s;
  const double duration_s = ecfg.settle.duration_s + ecfg.settle.hold_s + spec.jumps * per_jump_s + 2.0;

  ExecutiveController::Options copt;
  copt.jumps = static_cast<std::uint32_t>(spec.jumps);
  copt.on_jump = spec.on_jump;
  ExecutiveController controller(executive, copt, static_cast<std::size_t>(duration_s * sim_config.control_rate_hz) + 8);
  RunOptions ro;
  ro.stop_when_settled = false;
  ro.record_log = true;
  res.run = simulator.run(initial, controller, duration_s, ro);
  const RunResult& r = res.run;
  const std::vector<ExecutiveTick>& ticks = controller.ticks();
  res.termination = to_string(r.termination);
  res.simulated_s = r.end_time_s;
  res.end_stop_hits = r.end_stop_hits;
  res.run_regen_energy_j = r.energy.regen_j;
  // The simulator's own failure ends the run; it is no fault of the executive's.
  if (r.termination == Termination::kIntegratorFailure) res.simulator_failure = r.message;

  // Tick rows of the log, one per controller step, in order.
  std::vector<const LogRow*> tick_rows;
  tick_rows.reserve(ticks.size());
  for (const LogRow& w : r.log)
    if (w.event < 0 && tick_rows.size() < ticks.size()) tick_rows.push_back(&w);
  if (tick_rows.size() != ticks.size() && r.termination != Termination::kIntegratorFailure)
    throw std::logic_error("cyclic: " + std::to_string(tick_rows.size()) + " tick rows for " +
                           std::to_string(ticks.size()) + " executive ticks");
  const std::size_t n = std::min(tick_rows.size(), ticks.size());
  auto entered = [&](std::size_t k, fsm::Phase p) {
    return ticks[k].phase == p && (k == 0 || ticks[k - 1].phase != p);
  };
  auto left = [&](std::size_t k, fsm::Phase p) { return k > 0 && ticks[k - 1].phase == p && ticks[k].phase != p; };
  // A stance-check abort at tick k: Thrust -> Braking, the transition table's one edge
  // from Thrust to Braking (the landing impedance where the leg is).
  auto thrust_aborted_at = [&](std::size_t k) {
    return k > 0 && ticks[k - 1].phase == fsm::Phase::kThrust && ticks[k].phase == fsm::Phase::kBraking;
  };

  // Faults, and whether each stayed latched and damped to the end.
  for (std::size_t k = 0; k < n; ++k) {
    if (entered(k, fsm::Phase::kFault)) {
      char b[160];
      std::snprintf(b, sizeof b, "t = %.3f s: %s in %s", ticks[k].time_s, fsm::to_string(ticks[k].fault),
                    k > 0 ? fsm::to_string(ticks[k - 1].phase) : "start");
      res.faults.push_back(b);
      for (std::size_t i = k; i < n; ++i) {
        const ExecutiveTick& t = ticks[i];
        for (const DriveCommand& c : t.command)
          if (t.phase != fsm::Phase::kFault || c.kp_nm_per_rad != 0.0 || c.torque_ff_nm != 0.0 || !(c.kd_nm_s_per_rad > 0.0))
            res.fault_latched_and_damped = false;
      }
    }
  }
  // Detections against the truth.
  auto true_event_before = [&](EventKind kind, double t) {
    for (const Event& e : r.events)
      if (e.kind == kind && e.time_s <= t + 1e-12 && e.time_s >= t - kMatchWindowS) return true;
    return false;
  };
  auto true_event_within = [&](EventKind kind, double from_s, double to_s) {
    for (const Event& e : r.events)
      if (e.kind == kind && e.time_s >= from_s && e.time_s <= to_s + 1e-12) return true;
    return false;
  };
  for (std::size_t k = 0; k < n; ++k) {
    if (entered(k, fsm::Phase::kTouchdown) && !true_event_before(EventKind::kTouchdown, ticks[k].time_s))
      ++res.false_touchdown_detections;
    // A lift-off detection claims the ground force fell below the release threshold: it
    // is false if the true force is above it, or if no true lift-off comes within
    // kMatchWindowS before or kEarlyReleaseWindowS after (an extended leg slides out on
    // a few N, up to 15 ms seen, before it leaves).
    if (entered(k, fsm::Phase::kFlight)) {
      const double t = ticks[k].time_s;
      const bool force_above = tick_rows[k]->phase != Phase::kFlight &&
                               tick_rows[k]->contact_force_n.y() > ecfg.estimation.contact.release_n;
      if (force_above || !true_event_within(EventKind::kLiftoff, t - kMatchWindowS, t + kEarlyReleaseWindowS))
        ++res.false_liftoff_detections;
    }
  }

  // Jumps: from each entry into Thrust to the next.
  std::vector<std::size_t> starts;
  for (std::size_t k = 0; k < n; ++k)
    if (entered(k, fsm::Phase::kThrust)) starts.push_back(k);
  const double ground = sim_config.ground_height_m;
  // The plan's apex pose (its last sample): how far its CoM is above its tip.
  double plan_com_above_tip_at_apex = 0;
  {
    const trajectories::ThrustSample& a = thrust.samples[thrust.num_samples - 1];
    model::Kinematics kin;
    model::forward_kinematics<double>(nominal, model::Vec3(a.z_base_m, a.q_rad[0], a.q_rad[1]), model::Vec3::Zero(), kin);
    plan_com_above_tip_at_apex = kin.com.y() - kin.tip.y();
  }
  // The executive places the foot (Settle / Recover) at simulated time t: the phase of
  // the last tick at or before t.
  auto placing_foot_at = [&ticks](double t) {
    const auto after = std::upper_bound(ticks.begin(), ticks.end(), t,
                                        [](double x, const ExecutiveTick& k) { return x < k.time_s; });
    if (after == ticks.begin()) return false;
    const fsm::Phase p = std::prev(after)->phase;
    return p == fsm::Phase::kSettle || p == fsm::Phase::kRecover;
  };
  for (std::size_t s = 0; s < starts.size(); ++s) {
    const std::size_t k0 = starts[s], k1 = s + 1 < starts.size() ? starts[s + 1] : n - 1;
    const double t0 = ticks[k0].time_s, t1 = ticks[k1].time_s;
    JumpRecord j;
    j.index = static_cast<int>(s);
    j.thrust_start_s = t0;
    j.planned_apex_tip_height_m = thrust.planned_apex_tip_height_m;
    // The jump's flight: the longest airborne interval in its span (a true lift-off to
    // the next true touchdown). Shorter ones are hops: chatter at the lift-off or a
    // loss of contact during the thrust. The executive's own foot hops (lift-offs in
    // Settle / Recover: the foot placement, counted by fsm::Outputs::foot_hops) are
    // neither.
    int td_index = -1;
    {
      int lo = -1;
      double best = 0;
      for (std::size_t e = 0; e < r.events.size(); ++e) {
        const Event& ev = r.events[e];
        if (ev.time_s < t0 || ev.time_s > t1) continue;
        if (ev.kind == EventKind::kLiftoff) lo = placing_foot_at(ev.time_s) ? -1 : static_cast<int>(e);
        if (ev.kind == EventKind::kTouchdown && lo >= 0) {
          const double airborne = ev.time_s - r.events[lo].time_s;
          if (airborne > best) {
            best = airborne;
            j.liftoff_true_s = r.events[lo].time_s;
            td_index = static_cast<int>(e);
          }
          ++j.hops;
          lo = -1;
        }
      }
      if (td_index >= 0) {
        --j.hops;  // the flight itself
        const Event& ev = r.events[td_index];
        j.touchdown_true_s = ev.time_s;
        model::Kinematics kin;
        model::forward_kinematics<double>(m, ev.q, ev.v_minus, kin);
        j.impact_velocity_true_mps = -(kin.J_tip * ev.v_minus).y();
      }
    }
    for (std::size_t k = k0; k <= k1; ++k) {
      if (j.liftoff_detected_s < 0 && entered(k, fsm::Phase::kFlight)) j.liftoff_detected_s = ticks[k].time_s;
      if (j.touchdown_detected_s < 0 && entered(k, fsm::Phase::kTouchdown)) {
        j.touchdown_detected_s = ticks[k].time_s;
        j.predicted_impact_velocity_mps = ticks[k].predicted_impact_velocity_mps;
      }
      if (j.braking_end_s < 0 && j.touchdown_detected_s >= 0 && left(k, fsm::Phase::kBraking)) {
        j.braking_end_s = ticks[k].time_s;
        j.metered_landing_regen_j = ticks[k].landing_regen_energy_j;
        if (td_index >= 0) j.regen_energy_j = tick_rows[k]->energy.regen_j - regen_at_event(r, td_index);
      }
      if (ticks[k].jumps_completed > ticks[k0].jumps_completed) j.completed = true;
      if (k > k0 && thrust_aborted_at(k)) j.aborted = true;
    }
    if (j.touchdown_true_s >= 0 && j.touchdown_detected_s >= 0) j.detection_delay_s = j.touchdown_detected_s - j.touchdown_true_s;
    if (j.touchdown_true_s >= 0 && j.touchdown_detected_s < 0) ++res.missed_touchdowns;
    // Apex: the true CoM's highest point over the flight (ballistic: only gravity acts
    // vertically, whatever the joints do), as the tip height of the plan's apex pose.
    if (j.liftoff_true_s >= 0) {
      const double t_end = j.touchdown_true_s >= 0 ? j.touchdown_true_s : t1;
      double com_apex = -1e300;
      for (const LogRow& w : r.log) {
        if (w.time_s < j.liftoff_true_s || w.time_s > t_end) continue;
        model::Kinematics kin;
        model::forward_kinematics<double>(m, w.q, w.v, kin);
        com_apex = std::max(com_apex, kin.com.y());
        j.max_tip_height_m = std::max(j.max_tip_height_m, w.tip_m.y() - ground);
      }
      j.apex_com_height_m = com_apex - ground;
      j.apex_tip_height_m = j.apex_com_height_m - plan_com_above_tip_at_apex;
    }
    const double landing_end = j.braking_end_s >= 0 ? j.braking_end_s : t1;
    for (const Event& ev : r.events)
      if (ev.kind == EventKind::kLiftoff && j.touchdown_true_s >= 0 && ev.time_s > j.touchdown_true_s && ev.time_s <= landing_end)
        ++j.bounces;
    j.hops -= j.bounces;  // lift-offs after the landing are bounces, not hops
    j.cycle_regen_energy_j = tick_rows[k1]->energy.regen_j - tick_rows[k0]->energy.regen_j;
    res.total_regen_energy_j += j.regen_energy_j;
    res.jumps.push_back(j);
  }
  res.jumps_completed = n > 0 ? ticks[n - 1].jumps_completed : 0;
  res.foot_hops = n > 0 ? ticks[n - 1].foot_hops : 0;
  res.foot_placement_timeouts = n > 0 ? ticks[n - 1].foot_placement_timeouts : 0;
  // Stance-check aborts (Thrust -> Braking) against the truth over the check's window of
  // ticks ending at the abort's tick: true when the foot was off the ground at one of
  // them (campaign run 107: airborne for 7 ms, the abort came on the re-contact) or the
  // true force's mean over it was below the threshold, as the executive judges its
  // estimate. (The lowest true force in it is reported too.)
  {
    const long window = std::lround(ecfg.thrust.stance_check_window_s * sim_config.control_rate_hz);
    for (std::size_t k = 1; k < n; ++k) {
      if (!thrust_aborted_at(k)) continue;
      ++res.thrust_aborts;
      double lowest = 1e300, sum = 0;
      long count = 0;
      bool airborne = false;
      for (long i = std::max<long>(0, static_cast<long>(k) - window + 1); i <= static_cast<long>(k); ++i, ++count) {
        const LogRow& row = *tick_rows[static_cast<std::size_t>(i)];
        airborne = airborne || row.phase == Phase::kFlight;
        const double f = row.phase == Phase::kFlight ? 0.0 : row.contact_force_n.y();
        lowest = std::min(lowest, f);
        sum += f;
      }
      res.abort_true_min_force_n.push_back(lowest);
      if (!airborne && sum / static_cast<double>(count) >= ecfg.thrust.stance_min_force_n) ++res.false_thrust_aborts;
    }
  }

  // Limits and falls.
  for (const LogRow& w : r.log) {
    bool over = false;
    for (int q = 0; q < 2; ++q) {
      res.max_joint_speed_rad_per_s = std::max(res.max_joint_speed_rad_per_s, std::abs(w.v[q + 1]));
      over |= std::abs(w.v[q + 1]) > model::speed_limit_rad_per_s(m, q);  // the leg config's rating
    }
    res.speed_limit_violations += over ? 1 : 0;
    if (w.phase == Phase::kFlight)
      res.max_tip_depth_in_flight_m = std::max(res.max_tip_depth_in_flight_m, ground - w.tip_m.y());
  }
  const bool ground_hit = r.termination == Termination::kKneeGround || r.termination == Termination::kHipGround ||
                          r.termination == Termination::kGuideEnd;
  if (ground_hit) {
    const double t_fault = controller.first_fault_time_s();
    if (t_fault >= 0 && r.end_time_s >= t_fault) res.collapsed_after_fault = true;
    else res.fell = true;
  }
  if (spec.keep_logs) res.ticks = ticks;
  else res.run.log.clear();
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  res.cpu_time_s = thread_cpu_s() - cpu_start;
  return res;
}

void write_cyclic_csv(std::ostream& out, const std::vector<const CyclicResult*>& runs) {
  out << "landing,jump,thrust_start_s,liftoff_true_s,liftoff_detected_s,touchdown_true_s,touchdown_detected_s,"
         "detection_delay_ms,impact_velocity_mps,predicted_impact_velocity_mps,apex_tip_height_m,"
         "planned_apex_tip_height_m,regen_energy_j,cumulative_regen_energy_j,cycle_regen_energy_j,"
         "metered_landing_regen_j,bounces,hops,completed\n";
  char b[512];
  for (const CyclicResult* run : runs) {
    double cum = 0;
    for (const JumpRecord& j : run->jumps) {
      cum += j.regen_energy_j;
      std::snprintf(b, sizeof b, "%s,%d,%.6f,%.9f,%.6f,%.9f,%.6f,%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d,%d\n",
                    run->landing.c_str(), j.index + 1, j.thrust_start_s, j.liftoff_true_s, j.liftoff_detected_s,
                    j.touchdown_true_s, j.touchdown_detected_s, j.detection_delay_s >= 0 ? 1e3 * j.detection_delay_s : -1.0,
                    j.impact_velocity_true_mps, j.predicted_impact_velocity_mps, j.apex_tip_height_m,
                    j.planned_apex_tip_height_m, j.regen_energy_j, cum, j.cycle_regen_energy_j, j.metered_landing_regen_j,
                    j.bounces, j.hops, j.completed ? 1 : 0);
      out << b;
    }
  }
}

void write_executive_csv(std::ostream& out, const std::vector<ExecutiveTick>& ticks) {
  out << "time_s,phase,fault,contact,fresh_hip,fresh_knee,jumps_completed,jump_index,thrust_aborts,foot_hops,"
         "foot_placement_timeouts,base_height_m,base_velocity_mps,normal_force_n,"
         "tip_height_m,regen_energy_j,landing_regen_energy_j,last_liftoff_time_s,last_touchdown_time_s,"
         "predicted_touchdown_time_s,predicted_impact_velocity_mps";
  for (const char* j : {"hip", "knee"})
    out << ",cmd_" << j << "_position_rad,cmd_" << j << "_velocity_rad_per_s,cmd_" << j << "_kp_nm_per_rad,cmd_" << j
        << "_kd_nm_s_per_rad,cmd_" << j << "_torque_ff_nm";
  out << "\n";
  char b[192];  // a row's first fields: the time (%.17g: <= 24), two names, three flags, five counters (<= 10 digits)
  auto num = [&](double x) {
    std::snprintf(b, sizeof b, ",%.17g", x);
    out << b;
  };
  for (const ExecutiveTick& t : ticks) {
    std::snprintf(b, sizeof b, "%.17g,%s,%s,%d,%d,%d,%u,%u,%u,%u,%u", t.time_s, fsm::to_string(t.phase),
                  fsm::to_string(t.fault), t.contact ? 1 : 0, t.fresh[0] ? 1 : 0, t.fresh[1] ? 1 : 0, t.jumps_completed,
                  t.jump_index, t.thrust_aborts, t.foot_hops, t.foot_placement_timeouts);
    out << b;
    for (double x : {t.base_height_m, t.base_velocity_mps, t.normal_force_n, t.tip_height_m, t.regen_energy_j,
                     t.landing_regen_energy_j, t.last_liftoff_time_s, t.last_touchdown_time_s,
                     t.predicted_touchdown_time_s, t.predicted_impact_velocity_mps})
      num(x);
    for (const DriveCommand& c : t.command)
      for (double x : {c.position_rad, c.velocity_rad_per_s, c.kp_nm_per_rad, c.kd_nm_s_per_rad, c.torque_ff_nm}) num(x);
    out << "\n";
  }
}

}  // namespace springbok::sim
