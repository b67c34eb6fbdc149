// The energy meter against an exact integral of the battery power on a flight-like
// braking: one joint (the hip: its reflected rotor plus a link inertia) following a
// decelerating set point under the stiff thrust gains (3000 Nm/rad, Kd 20 Nm s/rad, as
// the executive's Flight ramp holds them), integrated at 1 us, read like the drives
// every 1 ms (exact readings: the test isolates the meter's model of the tick).
//
// What it pins: the reading samples the current at the tick's END, where the braking
// joint is slower than on the tick's average, so the end current's damping part
// Kd (v_ref - v_end) misstates the tick's mean current by Kd a dt / 2. A meter that
// holds the speed constant over the tick therefore misses Kd a v dt / 2 of power, which
// integrates over a braking from v0 to v1 to Kd dt (v0^2 - v1^2) / 4 per joint,
// whatever the deceleration profile, as long as the power stays positive (the Flight
// deficit of 3-7 % in docs/executive.md).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "springbok/estimation/energy_meter.hpp"
#include "springbok/model/actuator.hpp"
#include "springbok/model/battery.hpp"

namespace springbok::estimation {
namespace {

// One joint (the hip) of inertia `inertia_kgm2` under the held command, integrated by
// RK4 at 1 us (the power's zero crossings and the clamp's corners to ~1e-6 of a tick),
// the battery power's positive part by Simpson's rule: the simulator's ledger on one
// joint. The meter reads it every tick, exactly (no noise: the test isolates the
// meter's model of the tick).
struct Hip {
  static constexpr int kJoint = 0;
  static constexpr double kDt = 1e-3;
  static constexpr int kSteps = 1000;
  model::Model m = model::Model::from_config(model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml"),
                                             model::ModelOptions{.rotor_inertia_in_mass_matrix = true});
  // The reflected rotor (0.165 kg m^2) plus ~0.05 kg m^2 of thigh and shank about the hip.
  double inertia_kgm2 = m.reflected_rotor_inertia[kJoint] + 0.05;
  std::array<HeldCommand, 2> held{};
  double q = 0, v = 0, exact_j = 0;
  EnergyMeter meter{m};

  double current(double q_rad, double v_rad_per_s) const {
    const HeldCommand& c = held[kJoint];
    const double tau = c.kp_nm_per_rad * (c.position_rad - q_rad) +
                       c.kd_nm_s_per_rad * (c.velocity_rad_per_s - v_rad_per_s) + c.torque_ff_nm;
    return model::clamp_current(m, kJoint, model::current_from_reported_torque_a(m, kJoint, tau));
  }
  double accel(double q_rad, double v_rad_per_s) const {
    return model::torque_for_current(m, kJoint, current(q_rad, v_rad_per_s), v_rad_per_s, 0.0) / inertia_kgm2;
  }
  double regen_power(double q_rad, double v_rad_per_s) const {
    return std::max(0.0, model::battery_power_w(m.config.actuators[kJoint], current(q_rad, v_rad_per_s), 0.0,
                                                v_rad_per_s));
  }
  void read() { meter.add(model::Vec2(current(q, v), 0.0), model::Vec2(q, 0.0), kDt, held); }
  /// One tick under the held command; at sub-step `step_at` (if >= 0) the speed jumps
  /// to `stepped_rad_per_s` (an impact: instantaneous, no energy through the drive).
  void tick(int step_at = -1, double stepped_rad_per_s = 0) {
    const double h = kDt / kSteps;
    for (int s = 0; s < kSteps; ++s) {
      if (s == step_at) v = stepped_rad_per_s;
      const double a1 = accel(q, v);
      const double a2 = accel(q + 0.5 * h * v, v + 0.5 * h * a1);
      const double a3 = accel(q + 0.5 * h * (v + 0.5 * h * a1), v + 0.5 * h * a2);
      const double a4 = accel(q + h * (v + 0.5 * h * a2), v + h * a3);
      const double qn = q + h * (v + h * (a1 + a2 + a3) / 6.0), vn = v + h * (a1 + 2 * a2 + 2 * a3 + a4) / 6.0;
      exact_j += h / 6.0 * (regen_power(q, v) + 4.0 * regen_power(0.5 * (q + qn), 0.5 * (v + vn)) + regen_power(qn, vn));
      q = qn;
      v = vn;
    }
    read();
  }
};

TEST(EnergyMeter, StiffBrakingAgainstTheExactIntegral) {
  Hip hip;
  const double dt_s = Hip::kDt;
  // The joint leaves the push at -13 rad/s; the ramp's set point brakes it at a
  // constant 200 rad/s^2 to -1 rad/s with the matching feed-forward (the Flight ramp).
  const double v0_rad_per_s = -13.0, aref_rad_per_s2 = 200.0, duration_s = 0.06;
  auto set_point = [&](double t_s) {
    hip.held[Hip::kJoint] = {v0_rad_per_s * t_s + 0.5 * aref_rad_per_s2 * t_s * t_s,
                             v0_rad_per_s + aref_rad_per_s2 * t_s, 3000.0, 20.0, hip.inertia_kgm2 * aref_rad_per_s2};
  };
  set_point(0.0);
  hip.v = v0_rad_per_s;
  hip.read();
  for (int k = 0; k < std::lround(duration_s / dt_s); ++k) {
    hip.tick();
    set_point(dt_s * (k + 1));  // the next tick's command
  }
  const double v = hip.v, exact_j = hip.exact_j, metered_j = hip.meter.total_j();
  const HeldCommand& held = hip.held[Hip::kJoint];
  ASSERT_NEAR(v, held.velocity_rad_per_s, 0.5) << "off the ramp";
  // What a constant-speed meter misses (see above): Kd dt (v0^2 - v^2) / 4, less the part
  // of each tick that motors (the kp term swings the torque by kp v dt = 39 Nm inside a
  // tick, so the power crosses zero in most ticks and the clip drops the motoring part).
  const double constant_speed_deficit_j = held.kd_nm_s_per_rad * dt_s * (v0_rad_per_s * v0_rad_per_s - v * v) / 4.0;
  std::printf("exact %.5f J, metered %.5f J (%+.3f %%); a constant-speed meter would miss up to %.4f J (%.1f %%)\n",
              exact_j, metered_j, 100.0 * (metered_j / exact_j - 1.0), constant_speed_deficit_j,
              100.0 * constant_speed_deficit_j / exact_j);
  // Left to the meter: the first tick, with no acceleration yet (Kd a v dt^2 / 2 =
  // 0.026 J, 0.26 %), the parabola's acceleration centred half a tick early, and the
  // power's zero crossing inside each tick resolved by eight midpoints; measured -0.84 %.
  // A constant-speed meter (the acceleration zeroed) reads -7.1 % here, the Flight deficit of docs/executive.md.
  const double tolerance = 0.015 * exact_j;
  ASSERT_GT(0.7 * constant_speed_deficit_j, 3.0 * tolerance) << "the case would not tell the two meters apart";
  EXPECT_NEAR(metered_j, exact_j, tolerance);
}

// A touchdown: the joint at rest under a landing impedance is knocked to 7 rad/s inside
// a tick, then braked. No meter resolves the impact's own tick from one reading at its
// end (a speed step somewhere inside it), but the parabola through the readings before
// and after the step would put a ~5000 rad/s^2 acceleration into the next, smooth ticks:
// the meter must notice the step and keep the speed constant there.
TEST(EnergyMeter, ImpactSpeedStepAgainstTheExactIntegral) {
  Hip hip;
  hip.held[Hip::kJoint] = {0.0, 0.0, 400.0, 12.0, 0.0};  // a landing-like impedance
  hip.read();
  for (int k = 0; k < 5; ++k) hip.tick();  // at rest: nothing to meter, a clean history
  const double exact_before_impact_j = hip.exact_j, metered_before_impact_j = hip.meter.total_j();
  hip.tick(700, 7.0);  // the impact 0.7 ms into the tick
  const double exact_after_impact_j = hip.exact_j, metered_after_impact_j = hip.meter.total_j();
  hip.tick();
  const double next_tick_exact_j = hip.exact_j - exact_after_impact_j;
  const double next_tick_metered_j = hip.meter.total_j() - metered_after_impact_j;
  for (int k = 0; k < 150; ++k) hip.tick();  // zeta 0.65 at 43 rad/s: settled by 0.15 s
  ASSERT_LT(std::abs(hip.v), 0.5) << "not braked";
  const double landing_exact_j = hip.exact_j - exact_after_impact_j;
  const double landing_metered_j = hip.meter.total_j() - metered_after_impact_j;
  std::printf("impact tick: %.4f J exact, %.4f J metered; next tick %.4f J exact, %.4f J metered; after the "
              "impact tick %.4f J exact, %.4f J metered (%+.2f %%)\n",
              exact_after_impact_j - exact_before_impact_j, metered_after_impact_j - metered_before_impact_j,
              next_tick_exact_j, next_tick_metered_j, landing_exact_j, landing_metered_j,
              100.0 * (landing_metered_j / landing_exact_j - 1.0));
  // The tick after the impact with the speed held constant is off by Kd a v dt^2 / 2
  // for its true a (~ -400 rad/s^2: 0.017 J, ~5 % of the tick), measured -1.7 %; with
  // the step's acceleration in it, it reads -21.6 %.
  EXPECT_NEAR(next_tick_metered_j, next_tick_exact_j, 0.05 * next_tick_exact_j);
  // From the impact tick on, the ticks are smooth (measured -0.46 %; without the step
  // check -3.15 %):
  // the first-tick and parabola errors as in the braking test, at 1/5 of its jerk.
  EXPECT_NEAR(landing_metered_j, landing_exact_j, 0.01 * landing_exact_j);
}

}  // namespace
}  // namespace springbok::estimation
