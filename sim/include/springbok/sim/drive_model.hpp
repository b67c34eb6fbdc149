#pragma once
// The simulated drive's torque path (docs/sim.md, "Control, drives"): the MIT command's
// impedance at the link, turned into i_q by Kt and the gear alone (the drive knows no
// friction), clamped to the drive's peak, and the generalised joint torque that i_q
// makes against the joint's friction. The simulator's right-hand side and the MuJoCo
// harnesses (sim_bench) drive their legs through this one function.
#include "springbok/model/leg_model.hpp"
#include "springbok/sim/controller.hpp"

namespace springbok::sim {

struct DriveOutput {
  double iq_demand_a = 0;       ///< before the current clamp
  double iq_a = 0;              ///< after it
  double joint_torque_nm = 0;   ///< Kt i_q / eta - friction(qdot)
  double friction_nm = 0;       ///< friction(qdot)
};

/// Joint `j` (0 hip, 1 knee) at link position q and speed v under command c.
DriveOutput drive_joint(const model::Model& m, int j, const DriveCommand& c, double q, double v);

}  // namespace springbok::sim
