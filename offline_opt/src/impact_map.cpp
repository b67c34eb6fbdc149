#include "springbok/offline_opt/impact_map.hpp"

#include "springbok/model/impact.hpp"

namespace springbok::offline_opt {

std::vector<ImpactMapRow> compute_impact_map(const model::Model& m, int resolution) {
  const auto& hip = m.config.joints[0];
  const auto& knee = m.config.joints[1];
  std::vector<ImpactMapRow> rows;
  rows.reserve(static_cast<std::size_t>(resolution) * resolution);
  for (int i = 0; i < resolution; ++i) {
    const double qh = hip.position_min_rad + (hip.position_max_rad - hip.position_min_rad) * i / (resolution - 1);
    for (int j = 0; j < resolution; ++j) {
      const double qk = knee.position_min_rad + (knee.position_max_rad - knee.position_min_rad) * j / (resolution - 1);
      rows.push_back({qh, qk, model::impact_ratio_vertical_impulse(m, qh, qk), model::impact_ratio_sticking(m, qh, qk)});
    }
  }
  return rows;
}

}  // namespace springbok::offline_opt
