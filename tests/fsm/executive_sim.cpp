#include "executive_sim.hpp"

#include <cmath>
#include <cstring>

#include "springbok/model/config_hash.hpp"

namespace springbok::testing {

sim::LegState standing_state(const model::Model& m, const model::Vec2& q) {
  model::Kinematics k;
  model::forward_kinematics<double>(m, model::Vec3(0.0, q[0], q[1]), model::Vec3::Zero(), k);
  sim::LegState s;
  s.q = model::Vec3(-k.tip.y(), q[0], q[1]);
  return s;
}

std::unique_ptr<RecordedTable> record_push_table(const model::LegConfig& leg, const sim::SimConfig& sim_config) {
  sim::SimConfig c = sim_config;
  c.sensors.current_noise_std_a = 0;  // the table is the plan: no noise in it
  c.sensors.velocity_noise_std_rad_per_s = 0;
  sim::LegSimulator simulator(leg, c);
  const model::Model& m = simulator.model();
  // A crouch with the tip under the hip, then a stiff step to a near-straight leg:
  // the leg extends against the current limit and leaves the ground at ~2 m/s.
  const model::Vec2 crouch(-0.9, -1.8), extended(-0.3, -0.6);
  sim::RunOptions opt;
  opt.stop_when_settled = false;
  // First run: where the push lifts off. Second run: the same push, and from lift-off
  // a soft hold of the extended pose, so that the flight part of the table is smooth.
  sim::ImpedanceController push({extended[0], extended[1]}, {800.0, 800.0}, {10.0, 10.0});
  const sim::RunResult probe = simulator.run(standing_state(m, crouch), push, 0.4, opt);
  const sim::Event* probe_lo = probe.first(sim::EventKind::kLiftoff);
  auto out = std::make_unique<RecordedTable>();
  if (!probe_lo) return out;
  const double t_switch = probe_lo->time_s;
  struct PushThenHold final : sim::Controller {
    sim::JointCommands push{}, hold{};
    double t_switch = 0;
    sim::JointCommands step(const sim::SensorReadings& r) override { return r.time_s < t_switch ? push : hold; }
  } ctl;
  for (int j = 0; j < 2; ++j) {
    ctl.push[j] = sim::DriveCommand{extended[j], 0, 800.0, 10.0, 0};
    ctl.hold[j] = sim::DriveCommand{extended[j], 0, 150.0, 6.0, 0};
  }
  ctl.t_switch = t_switch;
  const sim::RunResult r = simulator.run(standing_state(m, crouch), ctl, 0.8, opt);
  const sim::Event* lo = r.first(sim::EventKind::kLiftoff);
  if (!lo) return out;
  out->true_liftoff_time_s = lo->time_s;
  int stance_samples = 0;
  for (const sim::LogRow& row : r.log) {
    if (row.event >= 0) continue;  // ticks only
    trajectories::ThrustSample s{};
    for (int j = 0; j < 2; ++j) {
      s.q_rad[j] = row.q[j + 1];
      s.v_rad_per_s[j] = row.v[j + 1];
      s.iq_a[j] = row.iq_a[j];
      s.tau_ff_nm[j] = row.joint_torque_nm[j];
    }
    s.z_base_m = row.q[0];
    if (row.time_s <= lo->time_s) stance_samples = static_cast<int>(out->samples.size()) + 1;
    out->samples.push_back(s);
    out->true_apex_tip_height_m = std::max(out->true_apex_tip_height_m, row.tip_m.y());
    for (int j = 0; j < 2; ++j) out->max_speed_rad_per_s = std::max(out->max_speed_rad_per_s, std::abs(row.v[j + 1]));
    // Up to the apex: the CoM's vertical velocity changes sign after lift-off.
    model::Kinematics k;
    model::forward_kinematics<double>(m, row.q, row.v, k);
    if (row.time_s > lo->time_s && (k.J_com * row.v).y() <= 0) break;
  }
  out->table = trajectories::ThrustTable{"synthetic_push",
                                         {model::leg_config_hash(leg), 0, "simulator", "impedance push", "test"},
                                         1.0 / c.control_rate_hz,
                                         stance_samples,
                                         static_cast<int>(out->samples.size()),
                                         out->samples.data(),
                                         out->true_apex_tip_height_m,
                                         std::sqrt(2.0 * m.gravity_mps2 * out->true_apex_tip_height_m),
                                         0.0};
  return out;
}

sim::JointCommands ExecutiveController::step(const sim::SensorReadings& r) {
  fsm::Inputs in{};
  in.time_s = r.time_s;
  for (int j = 0; j < 2; ++j) {
    in.joints[j].position_rad = r.position_rad[j];
    in.joints[j].velocity_rad_per_s = r.velocity_rad_per_s[j];
    in.joints[j].current_a = r.current_a[j];
    in.joints[j].fresh = !drop_reply(tick_, j);
  }
  in.bus_voltage_v = r.bus_voltage_v;
  in.request = request_at(r.time_s);
  inputs.push_back(in);
  around_step(true);
  const fsm::Outputs& o = ex_.step(in);
  around_step(false);
  outputs.push_back(o);
  output_bytes.emplace_back();
  std::memcpy(output_bytes.back().data(), &o, sizeof o);
  ++tick_;
  sim::JointCommands c{};
  for (int j = 0; j < 2; ++j)
    c[j] = sim::DriveCommand{o.joints[j].position_rad, o.joints[j].velocity_rad_per_s, o.joints[j].kp_nm_per_rad,
                             o.joints[j].kd_nm_s_per_rad, o.joints[j].torque_ff_nm};
  return c;
}

}  // namespace springbok::testing
