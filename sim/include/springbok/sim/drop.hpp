#pragma once
// The dropdown tests of the paper (Sec. III-E, Figs. 6-7): the leg falls from rest
// with its tip a given height above the ground, its joints held at a landing
// configuration by a joint impedance, and brakes after the impact.
#include <array>
#include <string>
#include <vector>

#include "springbok/sim/leg_sim.hpp"

namespace springbok::sim {

struct DropSpec {
  double height_m = 0.5;                 ///< tip above the ground at release
  std::array<double, 2> q_landing_rad{};  ///< hip, knee (also the impedance's set point)
  std::array<double, 2> kp_nm_per_rad{};
  std::array<double, 2> kd_nm_s_per_rad{};
  double duration_s = 2.0;
};

/// At rest, joints at q_landing, base placed so that the tip is height_m above z = 0.
LegState drop_initial_state(const model::Model& m, const DropSpec& spec);

struct DropSummary {
  double touchdown_time_s = 0;              ///< NaN if no touchdown
  double closed_form_touchdown_time_s = 0;  ///< sqrt(2 h / g)
  double impact_velocity_mps = 0;           ///< tip's downward speed just before touchdown
  double closed_form_impact_velocity_mps = 0;  ///< sqrt(2 g h)
  double impulse_normal_ns = 0, impulse_tangential_ns = 0;
  double energy_lost_at_impact_j = 0;
  bool sliding_at_impact = false;
  double peak_normal_force_n = 0;
  double regen_energy_j = 0;
  double net_battery_energy_j = 0;
  double copper_loss_j = 0, friction_loss_j = 0;
  double max_abs_iq_a = 0;
  int end_stop_hits = 0;
  int touchdowns = 0;
  bool settled = false;
  double final_hip_height_m = 0;
  double end_time_s = 0;
  std::string termination;
};

DropSummary summarize_drop(const model::Model& m, const DropSpec& spec, const RunResult& r);

/// Runs one drop (impedance controller at the landing configuration).
RunResult run_drop(LegSimulator& sim, const DropSpec& spec, const RunOptions& options = {});

struct DropCase {
  std::string name;
  DropSpec spec;
};
/// Fig. 6: the six landing configurations n.0-n.5 of the paper at one fixed impedance.
std::vector<DropCase> fig6_cases(double height_m, double duration_s);
/// Fig. 7: four impedance settings, soft to stiff, at configuration n.4.
std::vector<DropCase> fig7_cases(double height_m, double duration_s);

}  // namespace springbok::sim
