#pragma once
// Compiled landing table: the landing configuration and joint impedance of problem 40
// by impact velocity (trajectories/generated/landing_table.cpp, written by
// `offline_opt landing-table`), and the fixed baseline landing of config/landing.yaml.
// Run-time side: no allocation, no I/O; the lookup is a pure function.
//
// Lookup: piecewise-linear interpolation in the impact velocity between the two
// neighbouring entries, of q_landing, Kp and Kd each (every entry is a feasible
// optimum; between entries the linear blend is what the +-10 % robustness checks
// cover). Velocities outside [first, last] entry are refused, never extrapolated.
#include <cstdint>
#include <cstdio>
#include <string>

#include "springbok/trajectories/thrust_table.hpp"  // TableProvenance

namespace springbok::trajectories {

struct LandingGains {
  double q_landing_rad[2];
  double kp_nm_per_rad[2];
  double kd_nm_s_per_rad[2];
};

struct LandingEntry {
  double impact_velocity_mps;
  LandingGains gains;
  double predicted_regen_energy_j;
  double predicted_impact_loss_j;
  double impulse_ns[2];  ///< (x, z) on the tip
  double braking_duration_s;
};

struct LandingTable {
  TableProvenance provenance;
  int num_entries;             ///< sorted by impact velocity, increasing
  const LandingEntry* entries;
  LandingGains baseline;       ///< config/landing.yaml `baseline:` (not optimised)
};

namespace generated {
extern const LandingTable kLandingTable;  // generated/landing_table.cpp
}

inline const LandingTable& landing_table() { return generated::kLandingTable; }

enum class LandingLookup { kOk, kWrongLeg, kBelowRange, kAboveRange, kNotFinite };

inline const char* to_string(LandingLookup s) {
  switch (s) {
    case LandingLookup::kOk: return "ok";
    case LandingLookup::kWrongLeg: return "landing table built for another leg";
    case LandingLookup::kBelowRange: return "impact velocity below the landing table's range";
    case LandingLookup::kAboveRange: return "impact velocity above the landing table's range";
    case LandingLookup::kNotFinite: return "impact velocity not finite";
  }
  return "?";
}

/// Gains for `impact_velocity_mps` into `out` (untouched unless kOk).
inline LandingLookup lookup_landing(const LandingTable& t, std::uint64_t leg_config_hash, double impact_velocity_mps,
                                    LandingGains& out) {
  if (t.provenance.leg_config_hash != leg_config_hash) return LandingLookup::kWrongLeg;
  const double v = impact_velocity_mps;
  if (!(v == v) || v > 1e300 || v < -1e300) return LandingLookup::kNotFinite;
  if (t.num_entries < 1) return LandingLookup::kAboveRange;
  if (v < t.entries[0].impact_velocity_mps) return LandingLookup::kBelowRange;
  if (v > t.entries[t.num_entries - 1].impact_velocity_mps) return LandingLookup::kAboveRange;
  int i = 0;
  while (i + 1 < t.num_entries - 1 && t.entries[i + 1].impact_velocity_mps <= v) ++i;
  if (t.num_entries == 1) {
    out = t.entries[0].gains;
    return LandingLookup::kOk;
  }
  const LandingEntry& a = t.entries[i];
  const LandingEntry& b = t.entries[i + 1];
  const double s = (v - a.impact_velocity_mps) / (b.impact_velocity_mps - a.impact_velocity_mps);
  auto lerp = [s](double x, double y) { return s == 1.0 ? y : x + s * (y - x); };
  for (int j = 0; j < 2; ++j) {
    out.q_landing_rad[j] = lerp(a.gains.q_landing_rad[j], b.gains.q_landing_rad[j]);
    out.kp_nm_per_rad[j] = lerp(a.gains.kp_nm_per_rad[j], b.gains.kp_nm_per_rad[j]);
    out.kd_nm_s_per_rad[j] = lerp(a.gains.kd_nm_s_per_rad[j], b.gains.kd_nm_s_per_rad[j]);
  }
  return LandingLookup::kOk;
}

/// The message to refuse a lookup with (empty when kOk); for tools, allocates.
inline std::string landing_lookup_message(const LandingTable& t, std::uint64_t leg_config_hash, double v,
                                          LandingLookup s) {
  if (s == LandingLookup::kOk) return {};
  char buf[320];
  if (s == LandingLookup::kWrongLeg)
    std::snprintf(buf, sizeof buf,
                  "landing table was built for another leg (its leg config hash %016llx, this leg's %016llx): "
                  "regenerate it with `make tables`",
                  static_cast<unsigned long long>(t.provenance.leg_config_hash),
                  static_cast<unsigned long long>(leg_config_hash));
  else
    std::snprintf(buf, sizeof buf, "%s: %g m/s, the table covers [%g, %g] m/s", to_string(s), v,
                  t.num_entries ? t.entries[0].impact_velocity_mps : 0.0,
                  t.num_entries ? t.entries[t.num_entries - 1].impact_velocity_mps : 0.0);
  return buf;
}

}  // namespace springbok::trajectories
