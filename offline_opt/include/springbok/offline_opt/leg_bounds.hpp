#pragma once
// Bounds on the configuration part q = [z_base, q_hip, q_knee] of a node state that
// every trajectory optimisation of the leg imposes: the hip (the base frame's origin)
// above the ground, the joints inside their limits minus a margin.
#include <array>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "springbok/model/actuator.hpp"
#include "springbok/model/leg_model.hpp"
#include "springbok/offline_opt/solver.hpp"

namespace springbok::offline_opt {

inline void set_configuration_bounds(const model::Model& m, double min_hip_height_m, double position_margin_rad,
                                     sqp::Vec x_lo, sqp::Vec x_hi) {
  x_lo[0] = min_hip_height_m;
  for (int j = 0; j < model::kNumActuated; ++j) {
    const auto& joint = m.config.joints[j];
    x_lo[1 + j] = joint.position_min_rad + position_margin_rad;
    x_hi[1 + j] = joint.position_max_rad - position_margin_rad;
  }
}

/// The stance tip x from the hip (`stance.tip_x_from_hip_m` of takeoff.yaml and
/// landing.yaml) must lie where the tip can touch the ground: refused before any solve
/// (std::invalid_argument naming the key, the value and `source`).
inline void check_stance_tip_x(const model::Model& m, double tip_x_from_hip_m, const std::string& source) {
  const double x = tip_x_from_hip_m;
  if (!std::isfinite(x) || std::abs(x) >= m.leg_length_m())
    throw std::invalid_argument("stance.tip_x_from_hip_m " + std::to_string(x) + " m in " + source +
                                ": expected within +-" + std::to_string(m.leg_length_m()) +
                                " m (the straight leg's length), where the tip can stand");
}

/// A configured pose (the take-off's initial guess, a landing start or the baseline
/// landing) must lie inside the joints' limits (the leg config's position_limits_rad):
/// refused before any solve (std::invalid_argument naming the key, the value and
/// `source`). A pose outside them is a typo, not a starting point: the optimiser's
/// bounds would move it, and the baseline landing is commanded as it is.
inline void check_pose_within_joint_limits(const model::Model& m, const std::array<double, 2>& q_rad, const std::string& key,
                                           const std::string& source) {
  for (int j = 0; j < model::kNumActuated; ++j) {
    if (model::within_position_limits(m, j, q_rad[j])) continue;
    const auto& joint = m.config.joints[j];
    throw std::invalid_argument(key + " [" + std::to_string(q_rad[0]) + ", " + std::to_string(q_rad[1]) + "] rad in " + source +
                                ": expected each joint within the leg's position limits, " + (j == 0 ? "hip" : "knee") +
                                " [" + std::to_string(joint.position_min_rad) + ", " + std::to_string(joint.position_max_rad) +
                                "] rad");
  }
}

}  // namespace springbok::offline_opt
