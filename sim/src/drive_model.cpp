#include "springbok/sim/drive_model.hpp"

#include "springbok/model/actuator.hpp"

namespace springbok::sim {

DriveOutput drive_joint(const model::Model& m, int j, const DriveCommand& c, double q, double v) {
  DriveOutput o;
  const double tau_cmd =
      c.kp_nm_per_rad * (c.position_rad - q) + c.kd_nm_s_per_rad * (c.velocity_rad_per_s - v) + c.torque_ff_nm;
  // The drive turns the commanded link torque into i_q by Kt and the gear alone
  // (it knows no friction): current_for_torque at zero speed and acceleration.
  o.iq_demand_a = model::current_for_torque(m, j, tau_cmd, 0.0, 0.0);
  o.iq_a = model::clamp_current(m, j, o.iq_demand_a);
  o.joint_torque_nm = model::torque_for_current(m, j, o.iq_a, v, 0.0);  // Kt i_q / eta - friction
  o.friction_nm = model::friction_torque(m.config.actuators[j], v);
  return o;
}

}  // namespace springbok::sim
