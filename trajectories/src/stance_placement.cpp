#include "springbok/trajectories/stance_placement.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace springbok::trajectories {

double tip_x_from_hip_m(const model::Model& m, const double q_rad[2]) {
  model::Kinematics k;
  // The base height does not move the tip relative to the hip: z = 0.
  model::forward_kinematics<double>(m, model::Vec3(0.0, q_rad[0], q_rad[1]), model::Vec3::Zero(), k);
  return k.tip.x() - k.hip.x();
}

StancePlacement stance_placement(const ThrustTable& thrust, const LandingTable& landing, const model::Model& m) {
  StancePlacement p;
  p.thrust_tip_x_m = tip_x_from_hip_m(m, thrust.samples[0].q_rad);
  p.landing_tip_x_min_m = INFINITY;
  p.landing_tip_x_max_m = -INFINITY;
  bool finite = std::isfinite(p.thrust_tip_x_m);
  auto visit = [&](double v, const LandingGains& g) {
    const double x = tip_x_from_hip_m(m, g.q_landing_rad);
    finite = finite && std::isfinite(x);
    p.landing_tip_x_min_m = std::min(p.landing_tip_x_min_m, x);
    p.landing_tip_x_max_m = std::max(p.landing_tip_x_max_m, x);
    const double off = std::abs(x - p.thrust_tip_x_m);
    if (off > p.worst_offset_m) {
      p.worst_offset_m = off;
      p.worst_landing_tip_x_m = x;
      p.worst_impact_velocity_mps = v;
    }
  };
  for (int i = 0; i < landing.num_entries; ++i) {
    const LandingEntry& e = landing.entries[i];
    visit(e.impact_velocity_mps, e.gains);
    if (i + 1 == landing.num_entries) break;
    // Between entries the executive lands with the lookup's linear blend of the two
    // configurations, which leaves the curve tip x = const by its second order: sampled
    // where that deviation is largest (midway) and halfway to each end.
    const double dv = landing.entries[i + 1].impact_velocity_mps - e.impact_velocity_mps;
    for (double s : {0.25, 0.5, 0.75}) {
      LandingGains g;
      const double v = e.impact_velocity_mps + s * dv;
      // The table's own hash: this check is about placement; the leg check is separate.
      if (lookup_landing(landing, landing.provenance.leg_config_hash, v, g) == LandingLookup::kOk) visit(v, g);
    }
  }
  p.fits = finite && landing.num_entries > 0 && p.worst_offset_m <= kStancePlacementToleranceM;
  return p;
}

std::string check_stance_placement(const ThrustTable& thrust, const LandingTable& landing, const model::Model& m) {
  const StancePlacement p = stance_placement(thrust, landing, m);
  if (p.fits) return {};
  char buf[640];
  if (landing.num_entries < 1) {
    std::snprintf(buf, sizeof buf, "landing table (commit %s) has no entries: nothing to pair with thrust table '%s'",
                  landing.provenance.commit, thrust.name);
    return buf;
  }
  std::snprintf(buf, sizeof buf,
                "foot placement: thrust table '%s' (commit %s) starts with the tip at x = %+.4f m from the hip, the "
                "landing table (commit %s) touches down at x = %+.4f .. %+.4f m (worst %+.4f m at %.3f m/s, %.4f m "
                "off); the stuck foot must be within %.4f m of the start pose's tip x. Regenerate both with the same "
                "stance.tip_x_from_hip_m (config/takeoff.yaml, config/landing.yaml): `make tables`",
                thrust.name, thrust.provenance.commit, p.thrust_tip_x_m, landing.provenance.commit,
                p.landing_tip_x_min_m, p.landing_tip_x_max_m, p.worst_landing_tip_x_m, p.worst_impact_velocity_mps, p.worst_offset_m, kStancePlacementToleranceM);
  return buf;
}

}  // namespace springbok::trajectories
