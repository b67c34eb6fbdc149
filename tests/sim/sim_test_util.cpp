#include "sim_test_util.hpp"

namespace springbok::simtest {

const model::LegConfig& leg() {
  static const model::LegConfig c = model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml");
  return c;
}

const sim::SimConfig& sim_config() {
  static const sim::SimConfig c = sim::load_sim_config(SPRINGBOK_CONFIG_DIR "/sim.yaml");
  return c;
}

model::LegConfig lossless_leg() {
  model::LegConfig c = leg();
  for (auto& a : c.actuators) {
    a.static_friction_nm = 0;
    a.viscous_friction_nm_s_per_rad = 0;
    a.phase_resistance_ohm = 0;
  }
  return c;
}

sim::DropSpec must_show_drop() {
  sim::DropSpec s;
  s.height_m = 0.5;
  s.q_landing_rad = {0.6, 0.6};
  s.kp_nm_per_rad = {300, 300};
  s.kd_nm_s_per_rad = {10, 10};
  s.duration_s = 2.0;
  return s;
}

}  // namespace springbok::simtest
