#include "springbok/offline_opt/takeoff_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "springbok/model/actuator.hpp"
#include "springbok/model/battery.hpp"

namespace springbok::offline_opt {

namespace {

double violation_of(double value, double lo, double hi) { return std::max({0.0, lo - value, value - hi}); }

// Largest violation of every constraint and bound at the solution, in solver units.
double max_violation(TakeoffOcp& ocp, const Eigen::VectorXd& z) {
  sqp::OcpAsNlp nlp(ocp);
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  Eigen::VectorXd x_lo(n), x_hi(n), g_lo(m), g_hi(m), g(m);
  nlp.bounds(x_lo, x_hi, g_lo, g_hi);
  nlp.constraints(z, g);
  double worst = 0;
  for (int i = 0; i < n; ++i) worst = std::max(worst, violation_of(z[i], x_lo[i], x_hi[i]));
  for (int i = 0; i < m; ++i) worst = std::max(worst, violation_of(g[i], g_lo[i], g_hi[i]));
  return worst;
}

using State = Eigen::Matrix<double, 6, 1>;  // [q, v]

// The samples at 0, dt, 2 dt, ... up to `duration_s`, counted before the loop: a loop that
// adds dt to a time never ends on an infinite duration or a step below its rounding.
// More than kMaxAnalysisSamples (a 10 s trajectory at 0.1 ms) is refused: no jump lasts so
// long, and the take-off settings' ranges keep every solved one far below.
constexpr long kMaxAnalysisSamples = 100000;
long sample_count(double duration_s, double dt_s) {
  const double n = std::floor(duration_s / dt_s) + 1;
  if (!(dt_s > 0) || !(n <= kMaxAnalysisSamples)) {
    std::ostringstream msg;
    msg << "take-off analysis: " << duration_s << " s at a " << dt_s << " s step is more than " << kMaxAnalysisSamples
        << " samples";
    throw std::invalid_argument(msg.str());
  }
  return static_cast<long>(n);
}

// Open-loop re-simulation: the joint torques the plan implies, applied to the
// forward dynamics with the tip held until the planned lift-off, then free, up to
// the apex of the CoM. RK4 at `dt`.
double resimulate_apex(const model::Model& m, const TakeoffTrajectory& t, double dt) {
  const double t_takeoff = t.time_of(t.stance_intervals), t_end = t.time_of(t.intervals());
  auto torque_at = [&](double time) {
    const auto nq = node_quantities<double>(m, m.config.friction_coefficient, t.state_at(time));
    return model::Vec3(0.0, nq[kTorqueHip], nq[kTorqueKnee]);
  };
  auto f = [&](double time, const State& s, bool stance) {
    model::Data d;
    const model::Vec3 q = s.head<3>(), v = s.tail<3>(), tau = torque_at(time);
    if (stance)
      model::forward_dynamics_stance<double>(m, q, v, tau, d);
    else
      model::forward_dynamics_flight<double>(m, q, v, tau, d);
    State ds;
    ds << v, d.a;
    return ds;
  };
  State s;
  s << t.x[0].head<3>(), t.x[0].segment<3>(3);
  double best_tip = -1e9;
  const long steps = sample_count(t_end + 0.2, dt);
  for (long i = 0; i < steps; ++i) {
    const double time = i * dt;
    const bool stance = time < t_takeoff;
    const State k1 = f(time, s, stance), k2 = f(time + dt / 2, s + dt / 2 * k1, stance),
                k3 = f(time + dt / 2, s + dt / 2 * k2, stance), k4 = f(time + dt, s + dt * k3, stance);
    s += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    if (!stance) {
      model::Kinematics k;
      model::forward_kinematics<double>(m, model::Vec3(s.head<3>()), model::Vec3(s.tail<3>()), k);
      best_tip = std::max(best_tip, k.tip[1]);
      if ((k.J_com * s.tail<3>())[1] <= 0.0) break;  // the CoM's apex
    }
  }
  return best_tip;
}

}  // namespace

TakeoffAnalysis analyse_takeoff(const model::Model& m, TakeoffOcp& ocp, const TakeoffSolveReport& solve,
                                double resample_dt_s) {
  const TakeoffTrajectory& t = solve.trajectory;
  const double mu = m.config.friction_coefficient;
  TakeoffAnalysis a;
  const int N = t.intervals();
  model::Kinematics apex;
  model::forward_kinematics<double>(m, model::Vec3(t.x[N].head<3>()), model::Vec3(t.x[N].segment<3>(3)), apex);
  a.apex_tip_height_m = apex.tip[1];
  a.apex_hip_to_tip_m = apex.hip[1] - apex.tip[1];
  a.apex_com_height_m = apex.com[1];
  a.takeoff_com_velocity_mps = node_quantities<double>(m, mu, t.x[t.stance_intervals])[kComVelZ];
  a.impact_velocity_mps = std::sqrt(2.0 * m.gravity_mps2 * std::max(0.0, a.apex_tip_height_m));
  a.stance_duration_s = t.time_of(t.stance_intervals);
  a.flight_duration_s = t.time_of(N) - a.stance_duration_s;
  for (int k = 0; k <= N; ++k) {
    const auto nq = node_quantities<double>(m, mu, t.x[k]);
    a.peak_iq_a = std::max({a.peak_iq_a, std::abs(nq[kCurrentHip]), std::abs(nq[kCurrentKnee])});
    a.peak_torque_nm = std::max({a.peak_torque_nm, std::abs(nq[kTorqueHip]), std::abs(nq[kTorqueKnee])});
    a.peak_speed_radps = std::max({a.peak_speed_radps, std::abs(t.x[k][4]), std::abs(t.x[k][5])});
    for (int j = 0; j < 2; ++j) {
      a.max_limit_violation = std::max({a.max_limit_violation, std::abs(nq[kCurrentHip + j]) - model::current_limit_a(m, j),
                                        std::abs(nq[kTorqueHip + j]) - model::torque_limit_nm(m, j),
                                        std::abs(t.x[k][4 + j]) - ocp.speed_limit_rad_per_s()});
    }
  }
  a.max_constraint_violation = max_violation(ocp, solve.z);
  model::Kinematics k0;
  model::forward_kinematics<double>(m, model::Vec3(t.x[0].head<3>()), model::Vec3(t.x[0].segment<3>(3)), k0);
  const model::Vec2 tip0 = k0.tip;
  const long samples = sample_count(t.time_of(N), resample_dt_s);
  for (long i = 0; i < samples; ++i) {
    const double time = i * resample_dt_s;
    const auto x = t.state_at(time);
    const auto nq = node_quantities<double>(m, mu, x);
    a.max_guide_force_residual_n = std::max(a.max_guide_force_residual_n, std::abs(nq[kGuideForce]));
    a.max_iq_between_nodes_a = std::max({a.max_iq_between_nodes_a, std::abs(nq[kCurrentHip]), std::abs(nq[kCurrentKnee])});
    a.max_speed_between_nodes_radps = std::max({a.max_speed_between_nodes_radps, std::abs(x[4]), std::abs(x[5])});
    if (time < t.time_of(t.stance_intervals - 1)) {  // the last stance interval is the lift-off
      a.max_stance_tip_speed_mps = std::max(a.max_stance_tip_speed_mps, std::hypot(nq[kTipVelX], nq[kTipVelZ]));
      model::Kinematics k;
      model::forward_kinematics<double>(m, model::Vec3(x.head<3>()), model::Vec3(x.segment<3>(3)), k);
      a.max_stance_tip_offset_m = std::max(a.max_stance_tip_offset_m, (k.tip - tip0).norm());
    }
    for (int j = 0; j < 2; ++j)
      a.battery_energy_drawn_j -= model::battery_power_w<double>(m.config.actuators[j], nq[kCurrentHip + j], 0.0, x[4 + j]) *
                                  resample_dt_s;
  }
  a.resimulated_apex_tip_height_m = resimulate_apex(m, t, resample_dt_s);
  return a;
}

}  // namespace springbok::offline_opt
