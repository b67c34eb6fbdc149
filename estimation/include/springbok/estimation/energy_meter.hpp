#pragma once
// The regenerated-energy meter of the paper (eq. 33 without the inductive term, as
// its hardware monitor): from the measured i_q and joint speed of each drive through
// model/battery.hpp, the positive part of the total power into the battery, summed
// tick by tick, in total since construction (the executive differences it per jump).
#include <algorithm>

#include "springbok/model/battery.hpp"
#include "springbok/model/leg_model.hpp"

namespace springbok::estimation {

class EnergyMeter {
 public:
  explicit EnergyMeter(const model::Model& m) : m_(m) {}
  /// The readings of a tick that ended dt_s after the previous one. Over the tick the
  /// joint speed is the encoders' position difference / dt_s (exact on average, where
  /// the drives' filtered velocity lags ~1 ms: +15 % on a joint braking at the current
  /// limit) and the current the mean of the two readings.
  void add(const model::Vec2& current_a, const model::Vec2& position_rad, double dt_s) {
    if (started_ && dt_s > 0) {
      double p = 0;
      for (int j = 0; j < 2; ++j) {
        const double iq = 0.5 * (current_a[j] + last_current_a_[j]);
        const double speed = (position_rad[j] - last_position_rad_[j]) / dt_s;
        p += model::battery_power_w(m_.config.actuators[j], iq, 0.0, speed);
      }
      last_power_w_ = p;
      total_j_ += std::max(p, 0.0) * dt_s;
    }
    started_ = true;
    last_current_a_ = current_a;
    last_position_rad_ = position_rad;
  }
  void reset() {
    total_j_ = last_power_w_ = 0;
    started_ = false;
  }
  double total_j() const { return total_j_; }
  double last_power_w() const { return last_power_w_; }

 private:
  const model::Model& m_;
  double total_j_ = 0, last_power_w_ = 0;
  model::Vec2 last_current_a_ = model::Vec2::Zero(), last_position_rad_ = model::Vec2::Zero();
  bool started_ = false;
};

}  // namespace springbok::estimation
