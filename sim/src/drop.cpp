#include "springbok/sim/drop.hpp"

#include <cmath>
#include <limits>

namespace springbok::sim {

LegState drop_initial_state(const model::Model& m, const DropSpec& spec) {
  LegState s;
  s.q = model::Vec3(0.0, spec.q_landing_rad[0], spec.q_landing_rad[1]);
  model::Kinematics k;
  model::forward_kinematics<double>(m, s.q, s.v, k);
  s.q[0] = spec.height_m - k.tip.y();  // the tip is rigidly below the hip
  return s;
}

RunResult run_drop(LegSimulator& sim, const DropSpec& spec, const RunOptions& options) {
  ImpedanceController ctrl(spec.q_landing_rad, spec.kp_nm_per_rad, spec.kd_nm_s_per_rad);
  return sim.run(drop_initial_state(sim.model(), spec), ctrl, spec.duration_s, options);
}

DropSummary summarize_drop(const model::Model& m, const DropSpec& spec, const RunResult& r) {
  DropSummary s;
  const double g = m.gravity_mps2;
  s.closed_form_touchdown_time_s = std::sqrt(2.0 * spec.height_m / g);
  s.closed_form_impact_velocity_mps = std::sqrt(2.0 * g * spec.height_m);
  s.touchdown_time_s = std::numeric_limits<double>::quiet_NaN();
  s.impact_velocity_mps = std::numeric_limits<double>::quiet_NaN();
  if (const Event* td = r.first(EventKind::kTouchdown)) {
    s.touchdown_time_s = td->time_s;
    model::Kinematics k;
    model::forward_kinematics<double>(m, td->q, td->v_minus, k);
    s.impact_velocity_mps = -(k.J_tip * td->v_minus).y();
    s.impulse_tangential_ns = td->impulse_ns.x();
    s.impulse_normal_ns = td->impulse_ns.y();
    s.energy_lost_at_impact_j = td->energy_lost_j;
    s.sliding_at_impact = td->sliding;
  }
  for (const Event& e : r.events)
    if (e.kind == EventKind::kTouchdown) ++s.touchdowns;
  s.peak_normal_force_n = r.peak_normal_force_n;
  s.regen_energy_j = r.energy.regen_j;
  s.net_battery_energy_j = r.energy.battery_net_j;
  s.copper_loss_j = r.energy.copper_j;
  s.friction_loss_j = r.energy.friction_j;
  s.max_abs_iq_a = r.max_abs_iq_a;
  s.end_stop_hits = r.end_stop_hits;
  s.settled = r.settled;
  s.final_hip_height_m = r.final_state.q[0];
  s.end_time_s = r.end_time_s;
  s.termination = to_string(r.termination);
  return s;
}

namespace {
// The paper's six landing configurations (Fig. 5/6), [q_hip, q_knee] in radians.
constexpr std::array<std::array<double, 2>, 6> kConfigurations{{
    {0.0, 0.0}, {0.6, 0.6}, {1.2, 1.2}, {0.8, 0.4}, {0.6, 1.2}, {0.4, -0.4}}};
}  // namespace

std::vector<DropCase> fig6_cases(double height_m, double duration_s) {
  std::vector<DropCase> out;
  for (std::size_t i = 0; i < kConfigurations.size(); ++i) {
    DropSpec s;
    s.height_m = height_m;
    s.duration_s = duration_s;
    s.q_landing_rad = kConfigurations[i];
    // One moderate impedance for all six (the paper does not publish its values).
    s.kp_nm_per_rad = {150.0, 150.0};
    s.kd_nm_s_per_rad = {8.0, 8.0};
    out.push_back({"n." + std::to_string(i), s});
  }
  return out;
}

std::vector<DropCase> fig7_cases(double height_m, double duration_s) {
  struct Gains {
    const char* name;
    double kp, kd;
  };
  const Gains gains[] = {{"soft", 50.0, 4.0}, {"medium", 150.0, 8.0}, {"firm", 500.0, 15.0}, {"stiff", 2000.0, 30.0}};
  std::vector<DropCase> out;
  for (const Gains& g : gains) {
    DropSpec s;
    s.height_m = height_m;
    s.duration_s = duration_s;
    s.q_landing_rad = kConfigurations[4];
    s.kp_nm_per_rad = {g.kp, g.kp};
    s.kd_nm_s_per_rad = {g.kd, g.kd};
    out.push_back({std::string(g.name) + " kp" + std::to_string(static_cast<int>(g.kp)) + " kd" +
                       std::to_string(static_cast<int>(g.kd)),
                   s});
  }
  return out;
}

}  // namespace springbok::sim
