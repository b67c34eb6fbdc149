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

TEST(EnergyMeter, StiffBrakingAgainstTheExactIntegral) {
  const model::Model m = model::Model::from_config(model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml"),
                                                   model::ModelOptions{.rotor_inertia_in_mass_matrix = true});
  const int hip = 0;
  // The reflected rotor (0.165 kg m^2) plus ~0.05 kg m^2 of thigh and shank about the hip.
  const double inertia_kgm2 = m.reflected_rotor_inertia[hip] + 0.05;
  std::array<HeldCommand, 2> held{};
  // The joint leaves the push at -13 rad/s; the ramp's set point brakes it at a
  // constant 200 rad/s^2 to -1 rad/s with the matching feed-forward (the Flight ramp).
  const double v0_rad_per_s = -13.0, aref_rad_per_s2 = 200.0, dt_s = 1e-3, duration_s = 0.06;
  auto set_point = [&](double t_s) {
    held[hip] = {v0_rad_per_s * t_s + 0.5 * aref_rad_per_s2 * t_s * t_s, v0_rad_per_s + aref_rad_per_s2 * t_s, 3000.0,
                 20.0, inertia_kgm2 * aref_rad_per_s2};
  };
  set_point(0.0);
  constexpr int kSteps = 1000;  // 1 us: the power's zero crossings to ~1e-6 of a tick
  const double h = dt_s / kSteps;

  auto current = [&](double q, double v) {
    const HeldCommand& c = held[hip];
    const double tau =
        c.kp_nm_per_rad * (c.position_rad - q) + c.kd_nm_s_per_rad * (c.velocity_rad_per_s - v) + c.torque_ff_nm;
    return model::clamp_current(m, hip, model::current_from_reported_torque_a(m, hip, tau));
  };
  auto accel = [&](double q, double v) {
    return model::torque_for_current(m, hip, current(q, v), v, 0.0) / inertia_kgm2;
  };
  auto regen_power = [&](double q, double v) {
    return std::max(0.0, model::battery_power_w(m.config.actuators[hip], current(q, v), 0.0, v));
  };

  EnergyMeter meter(m);
  double q = 0, v = v0_rad_per_s, exact_j = 0;
  meter.add(model::Vec2(current(q, v), 0.0), model::Vec2(q, 0.0), dt_s, held);
  for (int k = 0; k < std::lround(duration_s / dt_s); ++k) {
    for (int s = 0; s < kSteps; ++s) {  // RK4 for the joint, Simpson for the energy
      const double a1 = accel(q, v);
      const double a2 = accel(q + 0.5 * h * v, v + 0.5 * h * a1);
      const double a3 = accel(q + 0.5 * h * (v + 0.5 * h * a1), v + 0.5 * h * a2);
      const double a4 = accel(q + h * (v + 0.5 * h * a2), v + h * a3);
      const double qn = q + h * (v + h * (a1 + a2 + a3) / 6.0), vn = v + h * (a1 + 2 * a2 + 2 * a3 + a4) / 6.0;
      exact_j += h / 6.0 * (regen_power(q, v) + 4.0 * regen_power(0.5 * (q + qn), 0.5 * (v + vn)) + regen_power(qn, vn));
      q = qn;
      v = vn;
    }
    meter.add(model::Vec2(current(q, v), 0.0), model::Vec2(q, 0.0), dt_s, held);
    set_point(dt_s * (k + 1));  // the next tick's command
  }
  ASSERT_NEAR(v, held[hip].velocity_rad_per_s, 0.5) << "off the ramp";
  // What a constant-speed meter misses (see above): Kd dt (v0^2 - v^2) / 4, less the part
  // of each tick that motors (the kp term swings the torque by kp v dt = 39 Nm inside a
  // tick, so the power crosses zero in most ticks and the clip drops the motoring part).
  const double constant_speed_deficit_j = held[hip].kd_nm_s_per_rad * dt_s * (v0_rad_per_s * v0_rad_per_s - v * v) / 4.0;
  std::printf("exact %.5f J, metered %.5f J (%+.3f %%); a constant-speed meter would miss up to %.4f J (%.1f %%)\n",
              exact_j, meter.total_j(), 100.0 * (meter.total_j() / exact_j - 1.0), constant_speed_deficit_j,
              100.0 * constant_speed_deficit_j / exact_j);
  // Left to the meter: the first tick, with no acceleration yet (Kd a v dt^2 / 2 =
  // 0.026 J, 0.26 %), the parabola's acceleration centred half a tick early, and the
  // power's zero crossing inside each tick resolved by eight midpoints; measured -0.84 %.
  // A constant-speed meter read -7.1 % here (measured at this commit with the
  // acceleration zeroed), the Flight deficit of docs/executive.md.
  const double tolerance = 0.015 * exact_j;
  ASSERT_GT(0.7 * constant_speed_deficit_j, 3.0 * tolerance) << "the case would not tell the two meters apart";
  EXPECT_NEAR(meter.total_j(), exact_j, tolerance);
}

}  // namespace
}  // namespace springbok::estimation
