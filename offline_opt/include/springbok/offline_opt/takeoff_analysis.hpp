#pragma once
// What a take-off solution achieves and whether it holds between the nodes: the
// summary the CLI writes, and the checks of the paper's Fig. 4 pitfall (a trajectory
// that satisfies the inverse dynamics only at the nodes).
#include "springbok/offline_opt/takeoff.hpp"

namespace springbok::offline_opt {

struct TakeoffAnalysis {
  double apex_tip_height_m = 0;
  double apex_hip_to_tip_m = 0;    ///< vertical hip-to-tip distance at the apex
  double apex_com_height_m = 0;
  double takeoff_com_velocity_mps = 0;
  double impact_velocity_mps = 0;  ///< falling from the apex tip height: sqrt(2 g h)
  double stance_duration_s = 0, flight_duration_s = 0;
  double peak_iq_a = 0, peak_torque_nm = 0, peak_speed_radps = 0;  ///< over the nodes
  double max_constraint_violation = 0;  ///< over all constraints and bounds, solver units
  double max_limit_violation = 0;       ///< current [A], torque [Nm], speed [rad/s] beyond their limits at the nodes
  // Re-sampled at `resample_dt_s` (the exact piecewise-cubic trajectory):
  double max_guide_force_residual_n = 0;  ///< guide force the motion would need
  double max_iq_between_nodes_a = 0;
  double max_speed_between_nodes_radps = 0;
  double max_stance_tip_speed_mps = 0;     ///< between the stance nodes, before the lift-off interval
  double max_stance_tip_offset_m = 0;      ///< |tip - its start| in stance
  double battery_energy_drawn_j = 0;  ///< net, both drives, inductive term dropped (the family's objective)
  // Open-loop forward simulation (RK4) under the re-sampled joint torques:
  double resimulated_apex_tip_height_m = 0;
};

TakeoffAnalysis analyse_takeoff(const model::Model& model, TakeoffOcp& ocp, const TakeoffSolveReport& solve,
                                double resample_dt_s = 1e-4);

}  // namespace springbok::offline_opt
