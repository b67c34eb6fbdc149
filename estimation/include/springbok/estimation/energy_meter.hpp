#pragma once
// The regenerated-energy meter of the paper (eq. 33 without the inductive term, as
// its hardware monitor): from the measured i_q and joint speed of each drive through
// model/battery.hpp, the positive part of the total power into the battery, summed
// tick by tick, in total since construction (the executive differences it per jump).
#include <algorithm>
#include <array>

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
  /// the drives held over it. The joint speed over the tick is the encoders' position
  /// difference / dt_s (exact on average; the drives' filtered velocity lags ~1 ms).
  /// The current is not one number over the tick: with a stiff impedance and a moving
  /// set point it jumps at the tick (a new q_ref: 3000 Nm/rad x 20 rad/s x 1 ms = 60 Nm)
  /// and decays while the joint catches up, and the reading samples only the end. So
  /// the current inside the tick is the held command's, evaluated along the
  /// linearly interpolated positions, offset to meet the measured current at the tick's
  /// end (the measurement carries what the model does not). Eight midpoints over the
  /// tick resolve the clamp's corners to ~1 % of the tick's energy.
  void add(const model::Vec2& current_a, const model::Vec2& position_rad, double dt_s,
           const std::array<HeldCommand, 2>& held) {
    if (started_ && dt_s > 0) {
      constexpr int kSub = 8;
      double e = 0;
      for (int s = 0; s < kSub; ++s) {
        const double frac = (s + 0.5) / kSub;
        double p = 0;
        for (int j = 0; j < 2; ++j) {
          const double speed = (position_rad[j] - last_position_rad_[j]) / dt_s;
          const double q_end = position_rad[j];
          const double q_mid = last_position_rad_[j] + frac * (position_rad[j] - last_position_rad_[j]);
          const double offset = current_a[j] - model::clamp_current(m_, j, command_current(j, held[j], q_end, speed));
          const double iq = model::clamp_current(m_, j, command_current(j, held[j], q_mid, speed) + offset);
          p += model::battery_power_w(m_.config.actuators[j], iq, 0.0, speed);
        }
        e += std::max(p, 0.0) * dt_s / kSub;
      }
      total_j_ += e;
      last_power_w_ = e / dt_s;
    }
    started_ = true;
    last_position_rad_ = position_rad;
  }
  void reset() {
    total_j_ = last_power_w_ = 0;
    started_ = false;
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
  bool started_ = false;
};

}  // namespace springbok::estimation
