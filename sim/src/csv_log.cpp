// The simulator's CSV log (leg_sim.hpp's write_csv): one row per LogRow, numbers in
// %.17g so that identical runs give identical bytes.
#include <cstdio>
#include <ostream>

#include "springbok/sim/leg_sim.hpp"

namespace springbok::sim {

void write_csv(std::ostream& out, const RunResult& r) {
  out << "time_s,phase,z_base_m,q_hip_rad,q_knee_rad,v_base_mps,v_hip_rad_per_s,v_knee_rad_per_s";
  for (const char* j : {"hip", "knee"})
    out << ",cmd_" << j << "_position_rad,cmd_" << j << "_velocity_rad_per_s,cmd_" << j << "_kp_nm_per_rad,cmd_" << j
        << "_kd_nm_s_per_rad,cmd_" << j << "_torque_ff_nm";
  out << ",iq_hip_a,iq_knee_a,tau_hip_nm,tau_knee_nm"
         ",meas_q_hip_rad,meas_q_knee_rad,meas_v_hip_rad_per_s,meas_v_knee_rad_per_s,meas_iq_hip_a,meas_iq_knee_a"
         ",contact_fx_n,contact_fz_n,tip_x_m,tip_z_m,battery_power_w,bus_voltage_v,bus_current_a,mechanical_energy_j"
         ",battery_net_energy_j,regen_energy_j,copper_loss_j,friction_loss_j,contact_work_j,impact_loss_j"
         ",projection_loss_j,event\n";
  char buf[32];
  auto num = [&](double x) {
    std::snprintf(buf, sizeof buf, ",%.17g", x);
    out << buf;
  };
  for (const LogRow& w : r.log) {
    std::snprintf(buf, sizeof buf, "%.17g", w.time_s);
    out << buf << ',' << static_cast<int>(w.phase);
    for (int i = 0; i < 3; ++i) num(w.q[i]);
    for (int i = 0; i < 3; ++i) num(w.v[i]);
    for (const DriveCommand& c : w.command) {
      num(c.position_rad);
      num(c.velocity_rad_per_s);
      num(c.kp_nm_per_rad);
      num(c.kd_nm_s_per_rad);
      num(c.torque_ff_nm);
    }
    for (double x : w.iq_a) num(x);
    for (double x : w.joint_torque_nm) num(x);
    for (double x : w.measured_q_rad) num(x);
    for (double x : w.measured_v_rad_per_s) num(x);
    for (double x : w.measured_iq_a) num(x);
    num(w.contact_force_n.x());
    num(w.contact_force_n.y());
    num(w.tip_m.x());
    num(w.tip_m.y());
    num(w.battery_power_w);
    num(w.bus_voltage_v);
    num(w.bus_current_a);
    num(w.mechanical_energy_j);
    const EnergyLedger& l = w.energy;
    for (double x : {l.battery_net_j, l.regen_j, l.copper_j, l.friction_j, l.contact_work_j, l.impact_loss_j,
                     l.projection_loss_j})
      num(x);
    out << ',' << w.event << '\n';
  }
}

}  // namespace springbok::sim
