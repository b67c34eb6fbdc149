#pragma once
// Compiled thrust trajectories: the take-off optimisation's 1 kHz solution as static
// data (trajectories/generated/, written by `offline_opt takeoff --table`), read at run
// time without allocation or I/O.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace springbok::trajectories {

/// One 1 kHz sample: references and feed-forward for the two joints (hip, knee).
struct ThrustSample {
  double q_rad[2];
  double v_rad_per_s[2];
  double tau_ff_nm[2];   ///< the link torque of the plan (inverse dynamics)
  double iq_a[2];        ///< the drive current the plan expects
  double z_base_m;       ///< the base height of the plan (for the estimators)
  /// What to send as the MIT command's torque_ff to get the plan: Kt i_q / eta. The
  /// drive turns a torque into a current by Kt and the gear alone, so this is
  /// tau_ff_nm plus the rotor-inertia and friction torques the drive must overcome.
  double drive_torque_ff_nm[2];
};

/// Where a table came from: a table built for another leg must never run.
struct TableProvenance {
  std::uint64_t leg_config_hash;  ///< model::leg_config_hash of the leg it was built for
  std::uint64_t problem_hash;     ///< fingerprint of the problem settings
  const char* solver;             ///< e.g. "sqp"
  const char* solver_settings;
  const char* commit;             ///< source commit of the generator
};

struct ThrustTable {
  const char* name;
  TableProvenance provenance;
  double dt_s;                ///< sample period
  int stance_samples;         ///< samples before lift-off
  int num_samples;            ///< up to the last sample at or before the apex (within one period)
  const ThrustSample* samples;
  double planned_apex_tip_height_m;
  double planned_impact_velocity_mps;  ///< falling from the apex tip height
  double takeoff_com_velocity_mps;
  std::span<const ThrustSample> all() const { return {samples, static_cast<std::size_t>(num_samples)}; }
};

/// Every compiled table, sorted by name.
std::span<const ThrustTable* const> thrust_tables();
/// nullptr when there is no such table.
const ThrustTable* find_thrust_table(std::string_view name);
/// Empty when `table` was built for the leg whose config hash is `leg_config_hash`,
/// otherwise the message to refuse it with.
std::string check_table_leg(const ThrustTable& table, std::uint64_t leg_config_hash);

}  // namespace springbok::trajectories
