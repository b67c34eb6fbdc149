#pragma once
// Bounds on the configuration part q = [z_base, q_hip, q_knee] of a node state that
// every trajectory optimisation of the leg imposes: the hip (the base frame's origin)
// above the ground, the joints inside their limits minus a margin.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>

#include "springbok/model/actuator.hpp"
#include "springbok/model/leg_model.hpp"
#include "springbok/model/strict_yaml.hpp"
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

/// The largest `limits.position_margin_rad` that leaves every joint a range of positions
/// (set_configuration_bounds): below half the smallest joint range, and with the knee's
/// bend fixed (`knee_bend_sign` +-1, the landing's knee_bend) below half the knee's range
/// on that side of straight. A margin at or above it crosses the bounds.
inline double max_position_margin_rad(const model::Model& m, int knee_bend_sign) {
  const auto& hip = m.config.joints[0];
  const auto& knee = m.config.joints[1];
  double knee_range = knee.position_max_rad - knee.position_min_rad;
  if (knee_bend_sign > 0) knee_range = knee.position_max_rad;
  if (knee_bend_sign < 0) knee_range = -knee.position_min_rad;
  return 0.5 * std::min(hip.position_max_rad - hip.position_min_rad, knee_range);
}

/// The leg-dependent limits of a take-off or landing problem, checked at load (before any
/// solve) where `limits` is the problem file's `limits` map: a ConfigError naming
/// file:line, the key, the value and the allowed range. Past these bounds the problem's
/// own bounds cross (no trajectory satisfies them), which the solver could only report
/// as "infeasible" without the key.
/// - position_margin_rad in [0, max_position_margin_rad);
/// - min_joint_height_m in [0, shank length): with the tip on the ground the knee is at
///   most one shank above it;
/// - min_normal_force_n (the take-off's, when `min_normal_force_n` is given) in [0, m g):
///   a floor at the weight or above forbids the counter-movement every jump starts with.
inline void check_limits_against_leg(const model::StrictNode& limits, const model::Model& m, double position_margin_rad,
                                     double min_joint_height_m, int knee_bend_sign,
                                     const double* min_normal_force_n = nullptr) {
  auto below = [&](const std::string& key, double value, double upper, const std::string& why) {
    if (value < upper) return;
    std::ostringstream msg;
    msg.precision(6);
    msg << "expected a number in [0, " << upper << ") (" << why << "), got " << value;
    limits.fail(key, msg.str());
  };
  below("position_margin_rad", position_margin_rad, max_position_margin_rad(m, knee_bend_sign),
        knee_bend_sign != 0 ? "half of the smallest joint range, the knee's on its bend side" : "half of the smallest joint range");
  below("min_joint_height_m", min_joint_height_m, m.config.shank_length_m, "the shank length");
  if (min_normal_force_n)
    below("min_normal_force_n", *min_normal_force_n, m.total_mass_kg * m.gravity_mps2, "the leg's weight");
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
