#pragma once
// The impact-ratio map of the paper's Fig. 5: how hard the ground hits the leg as a
// function of the landing configuration (q_hip, q_knee), for a vertical fall.
#include <array>
#include <string>
#include <vector>

#include "springbok/model/leg_model.hpp"

namespace springbok::offline_opt {

struct ImpactMapRow {
  double q_hip_rad, q_knee_rad;
  double impact_ratio;           ///< the paper's eq. 32 (vertical impulse) [N s / m]
  double impact_ratio_sticking;  ///< tip stuck at impact (both velocities zero) [N s / m]
};

/// The paper's six landing configurations n.0-n.5 [q_hip, q_knee] in rad.
inline constexpr std::array<std::array<double, 2>, 6> kPaperLandingConfigurations{
    {{0.0, 0.0}, {0.6, 0.6}, {1.2, 1.2}, {0.8, 0.4}, {0.6, 1.2}, {0.4, -0.4}}};

/// A resolution x resolution grid over both joints' position ranges.
std::vector<ImpactMapRow> compute_impact_map(const model::Model& m, int resolution);

}  // namespace springbok::offline_opt
