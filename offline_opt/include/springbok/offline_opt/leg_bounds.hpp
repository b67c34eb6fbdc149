#pragma once
// Bounds on the configuration part q = [z_base, q_hip, q_knee] of a node state that
// every trajectory optimisation of the leg imposes: the hip (the base frame's origin)
// above the ground, the joints inside their limits minus a margin.
#include "springbok/model/leg_model.hpp"
#include "springbok/offline_opt/sqp/nlp.hpp"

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

}  // namespace springbok::offline_opt
