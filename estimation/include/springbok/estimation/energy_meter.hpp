#pragma once
// The regenerated-energy meter of the paper (eq. 33 without the inductive term, as
// its hardware monitor): from the measured i_q and joint speed of each drive through
// model/battery.hpp, the positive part of the total power into the battery, summed
// tick by tick, in total since construction (the executive differences it per jump).
#include <algorithm>
#include <array>
#include <cmath>

#include "springbok/model/actuator.hpp"

#include "springbok/model/battery.hpp"
#include "springbok/model/leg_model.hpp"

namespace springbok::estimation {

/// The MIT command a drive held over the last tick (it applies
/// kp (q_ref - q) + kd (v_ref - qdot) + tau_ff continuously, clamped at the peak current).
struct HeldCommand {
  double position_rad = 0, velocity_rad_per_s = 0, kp_nm_per_rad = 0, kd_nm_s_per_rad = 0, torque_ff_nm = 0;
};

class EnergyMeter {
 public:
  explicit EnergyMeter(const model::Model& m) : m_(m) {}
  /// The readings of a tick that ended dt_s after the previous one, and the commands
  /// the drives held over it. The current is not one number over the tick: with a stiff
  /// impedance and a moving set point it jumps at the tick (a new q_ref: 3000 Nm/rad x
  /// 20 rad/s x 1 ms = 60 Nm) and changes while the joint moves, and the reading samples
  /// only the end. So the current inside the tick is the held command's, evaluated along
  /// the joint's path over the tick, offset to meet the measured current at the tick's
  /// end (the measurement carries what the model does not).
  ///
  /// The path is the parabola through the last three encoder readings: its mean speed is
  /// the position difference / dt_s (exact on average; the drives' filtered velocity lags
  /// ~1 ms) and its acceleration the second difference. The speed must vary inside the
  /// tick: the reading samples the damping part Kd (v_ref - v) at the tick's end, and a
  /// braking joint is slower there than on the tick's average, so with the speed held
  /// constant the meter took the tick's mean torque off by Kd a dt / 2 and missed
  /// Kd a v dt / 2 of regenerated power (less where the tick motors: the kp term swings
  /// the torque by kp v dt, ~40 Nm, inside a tick). In Flight (a 50-150 rad/s^2 at
  /// 12-19 rad/s under Kd 20) that was 0.6-1.4 Nm, 3-7 % of the flight's energy
  /// (docs/executive.md, "Measured"; tests/estimation/energy_meter_test.cpp).
  /// Eight midpoints over the tick resolve the clamp's corners to ~1 % of its energy.
  void add(const model::Vec2& current_a, const model::Vec2& position_rad, double dt_s,
           const std::array<HeldCommand, 2>& held) {
    if (started_ && dt_s > 0) {
      model::Vec2 mean_speed, accel;
      for (int j = 0; j < 2; ++j) {
        mean_speed[j] = (position_rad[j] - last_position_rad_[j]) / dt_s;
        // Centred at the previous reading, half a tick before this tick's middle.
        const double second_difference =
            have_speed_ ? 2.0 * (mean_speed[j] - last_speed_rad_per_s_[j]) / (dt_s + last_dt_s_) : 0.0;
        // A speed step inside one tick (an impact, a missed reply) is no parabola: the
        // second difference jumps by thousands of rad/s^2 (the first tick after a
        // touchdown read 6000 while the joint decelerated at 100), so the ticks whose
        // estimate jumps (two or three after a step) keep the speed constant. Smooth motion never jumps
        // that far (measured with noise, per tick: Flight <= 460, Thrust and Braking
        // 99.9 % <= 170 rad/s^2).
        accel[j] = std::abs(second_difference - last_second_difference_[j]) <= kSpeedStepAccelJumpRadPerS2
                       ? second_difference
                       : 0.0;
        last_second_difference_[j] = second_difference;
      }
      auto speed_at = [&](int j, double frac) { return mean_speed[j] + accel[j] * dt_s * (frac - 0.5); };
      auto position_at = [&](int j, double frac) {
        return last_position_rad_[j] + frac * (position_rad[j] - last_position_rad_[j]) +
               0.5 * accel[j] * dt_s * dt_s * frac * (frac - 1.0);
      };
      model::Vec2 offset;
      for (int j = 0; j < 2; ++j)
        offset[j] = current_a[j] - model::clamp_current(m_, j, command_current(j, held[j], position_rad[j], speed_at(j, 1.0)));
      constexpr int kSub = 8;
      double e = 0;
      for (int s = 0; s < kSub; ++s) {
        const double frac = (s + 0.5) / kSub;
        double p = 0;
        for (int j = 0; j < 2; ++j) {
          const double speed = speed_at(j, frac);
          const double iq =
              model::clamp_current(m_, j, command_current(j, held[j], position_at(j, frac), speed) + offset[j]);
          p += model::battery_power_w(m_.config.actuators[j], iq, 0.0, speed);
        }
        e += std::max(p, 0.0) * dt_s / kSub;
      }
      total_j_ += e;
      last_power_w_ = e / dt_s;
      last_speed_rad_per_s_ = mean_speed;
      last_dt_s_ = dt_s;
      have_speed_ = true;
    }
    started_ = true;
    last_position_rad_ = position_rad;
  }
  void reset() {
    total_j_ = last_power_w_ = 0;
    started_ = have_speed_ = false;
    last_second_difference_ = model::Vec2::Zero();
  }
  double total_j() const { return total_j_; }
  double last_power_w() const { return last_power_w_; }

 private:
  /// The current the drive makes of `c` at position q, speed qdot (before its clamp).
  double command_current(int j, const HeldCommand& c, double q, double qdot) const {
    const double tau = c.kp_nm_per_rad * (c.position_rad - q) + c.kd_nm_s_per_rad * (c.velocity_rad_per_s - qdot) +
                       c.torque_ff_nm;
    return model::current_from_reported_torque_a(m_, j, tau);
  }
  const model::Model& m_;
  double total_j_ = 0, last_power_w_ = 0;
  model::Vec2 last_position_rad_ = model::Vec2::Zero();
  static constexpr double kSpeedStepAccelJumpRadPerS2 = 1000.0;
  model::Vec2 last_speed_rad_per_s_ = model::Vec2::Zero();  // the previous tick's mean speed
  model::Vec2 last_second_difference_ = model::Vec2::Zero();  // its acceleration estimate
  double last_dt_s_ = 0;
  bool started_ = false, have_speed_ = false;
};

}  // namespace springbok::estimation
