#include "springbok/fsm/executive_config.hpp"

namespace springbok::fsm {

using model::Bound;
using model::StrictNode;

namespace {

// Ceilings (docs/config.md): far above any jump of this leg class, so that a typo (1e308
// passed as a gain or a timeout) is refused, not run. A phase, window or timeout of the
// executive lasts seconds at most.
constexpr double kMaxDurationS = 60.0;
constexpr double kMaxKpNmPerRad = 10000.0;  // the drive ranges' ceilings (firmware.yaml)
constexpr double kMaxKdNmSPerRad = 100.0;
constexpr double kMaxCurrentA = 1000.0;  // the leg config's ceiling
// A pole at the 1 kHz tick's Nyquist rate (about 3000 1/s) is the fastest a discrete
// observer can have; ten times that is certainly a typo.
constexpr double kMaxObserverGainPerS = 30000.0;

// Joint gains [hip, knee], each within the drive ranges' ceilings.
std::array<double, 2> gains(const StrictNode& n, const std::string& key, double max) {
  const auto g = n.numbers<2>(key, Bound::kNonNegative);
  if (g[0] > max || g[1] > max) n.fail(key, "expected gains in [0, " + std::to_string(max) + "]");
  return g;
}

Gains read_gains(const StrictNode& n) {
  Gains g;
  g.kp_nm_per_rad = gains(n, "kp_nm_per_rad", kMaxKpNmPerRad);
  g.kd_nm_s_per_rad = gains(n, "kd_nm_s_per_rad", kMaxKdNmSPerRad);
  return g;
}
}  // namespace

ExecutiveConfig read_executive_config(const StrictNode& root) {
  ExecutiveConfig c;
  c.tick_s = root.number_in("tick_s", 1e-4, 0.01);
  c.passive_damping_nm_s_per_rad = root.child("passive").numbers<2>("damping_nm_s_per_rad", Bound::kNonNegative);
  c.fault_damping_nm_s_per_rad = root.child("fault").numbers<2>("damping_nm_s_per_rad", Bound::kNonNegative);

  const StrictNode settle = root.child("settle");
  c.settle.duration_s = settle.number("duration_s", Bound::kPositive, kMaxDurationS, "s");
  c.settle.hold_s = settle.number("hold_s", Bound::kNonNegative, kMaxDurationS, "s");
  c.settle.gains = read_gains(settle);

  const StrictNode stance = root.child("stance");
  c.stance.mode = stance.string("mode", {"on_request", "cyclic"}) == "cyclic" ? StanceMode::kCyclic
                                                                           : StanceMode::kOnRequest;
  c.stance.dwell_s = stance.number("dwell_s", Bound::kNonNegative, kMaxDurationS, "s");

  const StrictNode thrust = root.child("thrust");
  c.thrust.gains = read_gains(thrust);
  c.thrust.feedforward = thrust.string("feedforward", {"plan_current", "plan_link_torque"}) == "plan_current"
                             ? ThrustFeedforward::kPlanCurrent
                             : ThrustFeedforward::kPlanLinkTorque;
  c.thrust.liftoff_window_s =
      thrust.number("liftoff_window_s", Bound::kPositive, kMaxDurationS, "s");
  c.thrust.start_blend_s = thrust.number("start_blend_s", Bound::kPositive, kMaxDurationS, "s");
  c.thrust.speed_guard_fraction = thrust.number_in("speed_guard_fraction", 0.5, 0.999);
  // The executive keeps the window in a fixed array (no allocation at run time).
  c.thrust.stance_check_window_s =
      thrust.number_in("stance_check_window_s", c.tick_s, kMaxStanceCheckWindowTicks * c.tick_s);
  // A force threshold at or below zero would never see a foot leave: the check off.
  c.thrust.stance_min_force_n = thrust.number("stance_min_force_n", Bound::kPositive);
  c.thrust.stance_check_replaced_from_s =
      thrust.number("stance_check_replaced_from_s", Bound::kNonNegative, kMaxDurationS, "s");
  c.thrust.max_consecutive_aborts = thrust.integer("max_consecutive_aborts", 1, 100);

  const StrictNode flight = root.child("flight");
  c.flight.touchdown_window_s =
      flight.number("touchdown_window_s", Bound::kPositive, kMaxDurationS, "s");
  c.flight.touchdown_tip_height_m = flight.number("touchdown_tip_height_m", Bound::kPositive);
  c.flight.ramp_margin_s = flight.number("ramp_margin_s", Bound::kNonNegative, kMaxDurationS, "s");
  c.flight.min_ramp_s = flight.number("min_ramp_s", Bound::kPositive, kMaxDurationS, "s");
  c.flight.ramp_max_acceleration_rad_per_s2 = flight.number("ramp_max_acceleration_rad_per_s2", Bound::kPositive);
  c.flight.touchdown_timeout_s =
      flight.number("touchdown_timeout_s", Bound::kPositive, kMaxDurationS, "s");
  c.flight.impact_velocity_clamp_mps = flight.number("impact_velocity_clamp_mps", Bound::kNonNegative);

  const StrictNode braking = root.child("braking");
  c.braking.rest_speed_rad_per_s = braking.number("rest_speed_rad_per_s", Bound::kPositive);
  c.braking.rest_hold_s = braking.number("rest_hold_s", Bound::kNonNegative, kMaxDurationS, "s");
  c.braking.min_duration_s =
      braking.number("min_duration_s", Bound::kNonNegative, kMaxDurationS, "s");
  c.braking.max_duration_s = braking.number("max_duration_s", Bound::kPositive, kMaxDurationS, "s");
  c.braking.soft_stop_zone_rad = braking.number_in("soft_stop_zone_rad", 0.0, 1.0);
  c.braking.soft_stop_kp_nm_per_rad = braking.numbers<2>("soft_stop_kp_nm_per_rad", Bound::kNonNegative);
  c.braking.soft_stop_kd_nm_s_per_rad = braking.numbers<2>("soft_stop_kd_nm_s_per_rad", Bound::kNonNegative);
  if (c.braking.max_duration_s < c.braking.min_duration_s)
    braking.fail("max_duration_s", "expected at least min_duration_s (" + std::to_string(c.braking.min_duration_s) + ")");

  const StrictNode recover = root.child("recover");
  c.recover.duration_s = recover.number("duration_s", Bound::kPositive, kMaxDurationS, "s");
  c.recover.hold_s = recover.number("hold_s", Bound::kNonNegative, kMaxDurationS, "s");
  c.recover.max_unloading = recover.number_in("max_unloading", 0.05, 0.95);

  const StrictNode park = root.child("park");
  c.park.duration_s = park.number_in("duration_s", 0.1, 10.0);
  c.park.hold_s = park.number_in("hold_s", 0.0, 5.0);
  c.park.release_s = park.number_in("release_s", 0.01, 5.0);
  c.park.rest_timeout_s = park.number_in("rest_timeout_s", 0.0, 10.0);
  c.park.max_friction_fraction = park.number_in("max_friction_fraction", 0.01, 0.9);
  c.park.min_knee_bend_rad = park.number_in("min_knee_bend_rad", 0.01, 1.0);

  const StrictNode placement = root.child("foot_placement");
  c.foot_placement.tolerance_m = placement.number("tolerance_m", Bound::kPositive);
  c.foot_placement.hop_blend_s =
      placement.number("hop_blend_s", Bound::kPositive, kMaxDurationS, "s");
  c.foot_placement.hold_s = placement.number("hold_s", Bound::kPositive, kMaxDurationS, "s");
  c.foot_placement.timeout_s = placement.number("timeout_s", Bound::kPositive, kMaxDurationS, "s");
  if (c.foot_placement.timeout_s < c.foot_placement.hop_blend_s + c.foot_placement.hold_s)
    placement.fail("timeout_s", "expected at least hop_blend_s + hold_s (" +
                                    std::to_string(c.foot_placement.hop_blend_s + c.foot_placement.hold_s) + " s)");

  const StrictNode safety = root.child("safety");
  c.safety.position_margin_rad = safety.number_in("position_margin_rad", 0.0, 0.5);
  c.safety.speed_limit_factor = safety.number_in("speed_limit_factor", 0.1, 3.0);
  c.safety.current_margin_a =
      safety.number("current_margin_a", Bound::kNonNegative, kMaxCurrentA, "A");
  c.safety.bus_voltage_range_v = safety.interval("bus_voltage_range_v", Bound::kPositive);
  c.safety.max_stale_ticks = safety.integer("max_stale_ticks", 0, 1000);
  c.safety.max_tick_gap_s = safety.number("max_tick_gap_s", Bound::kPositive, kMaxDurationS, "s");
  if (c.safety.max_tick_gap_s < c.tick_s)
    safety.fail("max_tick_gap_s", "expected at least tick_s (" + std::to_string(c.tick_s) + " s)");
  c.safety.max_kp_nm_per_rad =
      safety.number("max_kp_nm_per_rad", Bound::kPositive, kMaxKpNmPerRad, "Nm/rad");
  c.safety.max_kd_nm_s_per_rad =
      safety.number("max_kd_nm_s_per_rad", Bound::kPositive, kMaxKdNmSPerRad, "Nm s/rad");
  c.safety.base_height_range_m = safety.interval("base_height_range_m");

  const StrictNode est = root.child("estimation");
  c.estimation.observer_gain_per_s =
      est.number("observer_gain_per_s", Bound::kPositive, kMaxObserverGainPerS, "1/s");
  c.estimation.contact.attach_n = est.number("attach_n", Bound::kPositive);
  c.estimation.contact.release_n = est.number("release_n", Bound::kNonNegative);
  if (!(c.estimation.contact.release_n < c.estimation.contact.attach_n))
    est.fail("release_n", "expected below attach_n (" + std::to_string(c.estimation.contact.attach_n) +
                              " N): the hysteresis needs release < attach");

  // Gains the post-tick check would refuse must be refused here, at load.
  for (const auto* g : {&c.settle.gains, &c.thrust.gains})
    for (int j = 0; j < 2; ++j)
      if (g->kp_nm_per_rad[j] > c.safety.max_kp_nm_per_rad || g->kd_nm_s_per_rad[j] > c.safety.max_kd_nm_s_per_rad)
        (g == &c.settle.gains ? settle : thrust)
            .fail("kp_nm_per_rad", "expected gains within safety.max_kp_nm_per_rad / max_kd_nm_s_per_rad");
  return c;
}

ExecutiveConfig load_executive_config(const std::string& path) {
  ExecutiveConfig c = model::read_strict(model::StrictDocument::from_file(path), read_executive_config);
  c.source = path;
  return c;
}

ExecutiveConfig parse_executive_config(const std::string& yaml_text, const std::string& name) {
  ExecutiveConfig c = model::read_strict(model::StrictDocument::from_string(yaml_text, name), read_executive_config);
  c.source = name;
  return c;
}

}  // namespace springbok::fsm
