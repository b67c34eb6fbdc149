#pragma once
// The regenerated-energy meter of the paper (eq. 33 without the inductive term, as
// its hardware monitor): from the measured i_q and joint speed of each drive through
// model/battery.hpp, the positive part of the total power into the battery, integrated
// over the ticks, in total since construction (the executive differences it per jump).
#include <algorithm>

#include "springbok/model/battery.hpp"
#include "springbok/model/leg_model.hpp"

namespace springbok::estimation {

class EnergyMeter {
 public:
  explicit EnergyMeter(const model::Model& m) : m_(m) {}
  /// The readings of a tick that ended dt_s after the previous one: the positive part
  /// of the power is integrated by the trapezoid between the two (the sampled power
  /// is smooth between ticks except where the current clamp engages).
  void add(const model::Vec2& current_a, const model::Vec2& v_rad_per_s, double dt_s) {
    double p = 0;
    for (int j = 0; j < 2; ++j)
      p += model::battery_power_w(m_.config.actuators[j], current_a[j], 0.0, v_rad_per_s[j]);
    if (started_) total_j_ += 0.5 * (std::max(p, 0.0) + std::max(last_power_w_, 0.0)) * dt_s;
    started_ = true;
    last_power_w_ = p;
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
  bool started_ = false;
};

}  // namespace springbok::estimation
