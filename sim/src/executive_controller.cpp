#include "springbok/sim/executive_controller.hpp"

namespace springbok::sim {

ExecutiveController::ExecutiveController(fsm::Executive& executive, const Options& options, std::size_t expected_ticks)
    : exec_(executive), options_(options) {
  ticks_.reserve(expected_ticks);
}

JointCommands ExecutiveController::step(const SensorReadings& r) {
  inputs_.time_s = r.time_s;
  inputs_.bus_voltage_v = r.bus_voltage_v;
  for (int j = 0; j < 2; ++j) {
    // The sensor model already holds a missed reply's values; the executive sees the
    // flag and decides what to do with stale data.
    inputs_.joints[j] = fsm::JointReading{r.position_rad[j], r.velocity_rad_per_s[j], r.current_a[j], r.fresh[j]};
  }
  inputs_.request = started_ ? fsm::Request::kNone : fsm::Request::kStart;
  started_ = true;
  const fsm::Outputs& out = exec_.step(inputs_);

  JointCommands cmd{};
  for (int j = 0; j < 2; ++j) {
    const fsm::JointCommand& c = out.joints[j];
    cmd[j] = DriveCommand{c.position_rad, c.velocity_rad_per_s, c.kp_nm_per_rad, c.kd_nm_s_per_rad, c.torque_ff_nm};
  }
  ExecutiveTick t;
  t.time_s = r.time_s;
  t.phase = out.phase;
  t.fault = out.fault;
  t.contact = out.contact;
  t.fresh = r.fresh;
  t.jumps_completed = out.jumps_completed;
  t.jump_index = out.jump_index;
  t.thrust_aborts = out.thrust_aborts;
  t.foot_hops = out.foot_hops;
  t.foot_placement_timeouts = out.foot_placement_timeouts;
  t.base_height_m = out.base_height_m;
  t.base_velocity_mps = out.base_velocity_mps;
  t.normal_force_n = out.normal_force_n;
  t.tip_height_m = out.tip_height_m;
  t.regen_energy_j = out.regen_energy_j;
  t.landing_regen_energy_j = out.landing_regen_energy_j;
  t.last_touchdown_time_s = out.last_touchdown_time_s;
  t.last_liftoff_time_s = out.last_liftoff_time_s;
  t.predicted_apex_com_height_m = out.predicted_apex_com_height_m;
  t.predicted_touchdown_time_s = out.predicted_touchdown_time_s;
  t.predicted_impact_velocity_mps = out.predicted_impact_velocity_mps;
  t.command = cmd;
  const bool jump_completed = !ticks_.empty() && out.jumps_completed > ticks_.back().jumps_completed;
  ticks_.push_back(t);
  if (jump_completed && options_.on_jump) options_.on_jump(out.jumps_completed);

  if (out.phase == fsm::Phase::kFault && first_fault_s_ < 0) first_fault_s_ = r.time_s;
  if (first_fault_s_ >= 0 && r.time_s - first_fault_s_ >= options_.after_fault_s) finished_ = true;
  if (out.jumps_completed >= options_.jumps && out.phase == fsm::Phase::kStance) finished_ = true;
  return cmd;
}

}  // namespace springbok::sim
