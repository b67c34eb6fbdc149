#include "leg_dynamics.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "springbok/model/actuator.hpp"
#include "springbok/model/battery.hpp"
#include "springbok/sim/drive_model.hpp"

namespace springbok::sim::detail {

using model::Vec2;
using model::Vec3;

LegDynamics::LegDynamics(const model::LegConfig& leg, const SimConfig& c)
    : m(model::Model::from_config(leg, model::ModelOptions{.rotor_inertia_in_mass_matrix = true})),
      cfg(c),
      tick_s(1.0 / c.control_rate_hz),
      compliant_damping_n_s_per_m_(2.0 * c.contact.compliant.damping_ratio *
                                   std::sqrt(c.contact.compliant.stiffness_n_per_m * m.total_mass_kg)) {}

void LegDynamics::drive(const Vec3& q, const Vec3& v, Eval& e) const {
  for (int j = 0; j < 2; ++j) {
    const model::ActuatorConfig& act = m.config.actuators[j];
    const double vj = v[j + 1];
    const DriveOutput o = drive_joint(m, j, cmd[j], q[j + 1], vj);
    e.iq_demand[j] = o.iq_demand_a;
    const double iq = o.iq_a;
    e.iq[j] = iq;
    e.tau[j] = o.joint_torque_nm;
    e.fric[j] = o.friction_nm;
    e.p_batt += model::battery_power_w(act, iq, 0.0, vj);  // inductive term dropped (paper)
    e.copper += model::copper_loss_w(act, iq);
    e.fric_power += e.fric[j] * vj;
  }
}

void LegDynamics::evaluate(const double* Y, Eval& e) {
  const Vec3 q(Y[kQ], Y[kQ + 1], Y[kQ + 2]);
  const Vec3 v(Y[kV], Y[kV + 1], Y[kV + 2]);
  e = Eval{};
  drive(q, v, e);
  const Vec3 tau(0.0, e.tau[0], e.tau[1]);
  const double mu = m.config.friction_coefficient;
  switch (phase) {
    case Phase::kFlight:
      model::forward_dynamics_flight<double>(m, q, v, tau, d_);
      e.a = d_.a;
      break;
    case Phase::kStick:
      model::forward_dynamics_stance<double>(m, q, v, tau, d_);
      e.a = d_.a;
      e.f = d_.contact_force;
      break;
    case Phase::kSlide:
      model::forward_dynamics_sliding<double>(m, q, v, tau, mu, slide_sigma, d_);
      e.a = d_.a;
      e.f = d_.contact_force;
      e.slide_normal_gain = d_.tip_inverse_inertia.row(1).dot(Vec2(-slide_sigma * mu, 1.0));
      break;
    case Phase::kClamped: {
      // The base held on the guide (a_z = 0): the joint rows of B a + h = tau alone;
      // the guide's row is the clamp force, which does no work (v_z = 0).
      model::compute_dynamics_terms<double>(m, q, v, d_);
      const Vec2 joint_rhs(tau[1] - d_.h[1], tau[2] - d_.h[2]);
      const Vec2 a_joints = d_.B.block<2, 2>(1, 1).ldlt().solve(joint_rhs);
      e.a = Vec3(0.0, a_joints[0], a_joints[1]);
      break;
    }
    case Phase::kCompliant: {
      model::forward_kinematics<double>(m, q, v, d_.kin);
      const Vec2 tip_v = d_.kin.J_tip * v;
      const auto& cc = cfg.contact.compliant;
      const double pen = cfg.ground_height_m - d_.kin.tip.y();
      const double fn = std::max(0.0, cc.stiffness_n_per_m * pen - compliant_damping_n_s_per_m_ * tip_v.y());
      e.f = Vec2(-mu * fn * std::tanh(tip_v.x() / cc.friction_regularisation_velocity_mps), fn);
      const Vec3 tau_c = tau + d_.kin.J_tip.transpose() * e.f;
      model::forward_dynamics_flight<double>(m, q, v, tau_c, d_);
      e.a = d_.a;
      break;
    }
  }
  e.tip = d_.kin.tip;
  e.tip_v = d_.kin.J_tip * v;
  e.knee_z = d_.kin.knee.y();
  e.contact_power = e.f.dot(e.tip_v);
}

bool LegDynamics::rhs(const double* Y, double* D) {
  Eval e;
  evaluate(Y, e);
  ++rhs_evals;
  for (int i = 0; i < 3; ++i) {
    D[kQ + i] = Y[kV + i];
    D[kV + i] = e.a[i];
  }
  D[kEBatt] = e.p_batt;
  D[kERegen] = std::max(0.0, e.p_batt);
  D[kECopper] = e.copper;
  D[kEFric] = e.fric_power;
  D[kEContact] = e.contact_power;
  return std::isfinite(e.a.sum());
}

void LegDynamics::root_values(const double* Y, double* g) {
  ++root_evals;
  Eval e;
  evaluate(Y, e);
  const double mu = m.config.friction_coefficient;
  for (int i = 0; i < kNumRoots; ++i) g[i] = 1.0;
  switch (phase) {
    case Phase::kFlight:
      g[kRootPrimary] = e.tip.y() - cfg.ground_height_m + touchdown_root_depth_m;
      break;
    case Phase::kCompliant:
      g[kRootPrimary] = e.tip.y() - cfg.ground_height_m;
      break;
    case Phase::kStick:
      g[kRootPrimary] = e.f.y();
      g[kRootSecond] = mu * e.f.y() - e.f.x();
      g[kRootThird] = mu * e.f.y() + e.f.x();
      break;
    case Phase::kSlide:
      g[kRootPrimary] = e.f.y();
      g[kRootSecond] = e.tip_v.x();
      g[kRootThird] = e.slide_normal_gain;  // Painlevé: sliding loses its consistency at 0
      break;
    case Phase::kClamped: break;  // the tip is out of reach of the ground (checked at the start)
  }
  const auto& jh = m.config.joints[0];
  const auto& jk = m.config.joints[1];
  g[kRootHipMax] = Y[kQ + 1] - jh.position_max_rad;
  g[kRootHipMin] = Y[kQ + 1] - jh.position_min_rad;
  g[kRootKneeMax] = Y[kQ + 2] - jk.position_max_rad;
  g[kRootKneeMin] = Y[kQ + 2] - jk.position_min_rad;
  g[kRootKnee] = e.knee_z - cfg.ground_height_m;
  g[kRootHip] = Y[kQ] - cfg.ground_height_m;
  g[kRootGuide] = Y[kQ] - cfg.guide_lower_end_hip_height_m;
  g[kRootCurrentHip] = std::abs(e.iq_demand[0]) - model::current_limit_a(m, 0);
  g[kRootCurrentKnee] = std::abs(e.iq_demand[1]) - model::current_limit_a(m, 1);
}

void LegDynamics::root_directions(int* dir) const {
  const int common[kNumRoots] = {-1, 0, 0, +1, -1, +1, -1, -1, -1, -1, 0, 0};
  for (int i = 0; i < kNumRoots; ++i) dir[i] = common[i];
  switch (phase) {
    case Phase::kFlight: break;
    case Phase::kStick: dir[kRootSecond] = -1; dir[kRootThird] = -1; break;
    // Sliding ends when the tangential velocity returns through zero: only that
    // direction, so the ~1e-17 m/s left at a slip's start cannot re-trigger.
    case Phase::kSlide:
      dir[kRootSecond] = slide_sigma > 0 ? -1 : +1;
      dir[kRootThird] = -1;
      break;
    case Phase::kCompliant: dir[kRootPrimary] = +1; break;
    case Phase::kClamped: break;
  }
}

LegState LegDynamics::state(const double* Y) {
  LegState s;
  s.q = Vec3(Y[kQ], Y[kQ + 1], Y[kQ + 2]);
  s.v = Vec3(Y[kV], Y[kV + 1], Y[kV + 2]);
  return s;
}

void LegDynamics::set_state(double* Y, const LegState& s) {
  for (int i = 0; i < 3; ++i) {
    Y[kQ + i] = s.q[i];
    Y[kV + i] = s.v[i];
  }
}

EnergyLedger LegDynamics::ledger(const double* Y, const EnergyLedger& discrete) {
  EnergyLedger l = discrete;
  l.battery_net_j = Y[kEBatt];
  l.regen_j = Y[kERegen];
  l.copper_j = Y[kECopper];
  l.friction_j = Y[kEFric];
  l.contact_work_j = Y[kEContact];
  return l;
}

double LegDynamics::project(LegState& s) const {
  const double e0 = mechanical_energy(m, s);
  model::Data w;
  for (int it = 0; it < 3; ++it) {
    model::compute_dynamics_terms<double>(m, s.q, Vec3::Zero(), w);
    if (phase == Phase::kStick) {
      const Vec2 err = w.kin.tip - anchor;
      const Eigen::Matrix<double, 3, 2> BiJt = w.B.llt().solve(w.kin.J_tip.transpose());
      s.q -= BiJt * (w.kin.J_tip * BiJt).inverse() * err;
    } else {
      const double err = w.kin.tip.y() - cfg.ground_height_m;
      const Vec3 BiJt = w.B.llt().solve(w.kin.J_tip.row(1).transpose());
      s.q -= BiJt * (err / w.kin.J_tip.row(1).dot(BiJt));
    }
  }
  model::compute_dynamics_terms<double>(m, s.q, Vec3::Zero(), w);
  if (phase == Phase::kStick) {
    const Eigen::Matrix<double, 3, 2> BiJt = w.B.llt().solve(w.kin.J_tip.transpose());
    s.v -= BiJt * (w.kin.J_tip * BiJt).inverse() * (w.kin.J_tip * s.v);
  } else {
    const Vec3 BiJt = w.B.llt().solve(w.kin.J_tip.row(1).transpose());
    s.v -= BiJt * (w.kin.J_tip.row(1).dot(s.v) / w.kin.J_tip.row(1).dot(BiJt));
  }
  return e0 - mechanical_energy(m, s);
}

bool LegDynamics::drift_exceeds(const LegState& s) const {
  if (phase != Phase::kStick && phase != Phase::kSlide) return false;
  model::Kinematics k;
  model::forward_kinematics<double>(m, s.q, s.v, k);
  const Vec2 tv = k.J_tip * s.v;
  const double pt = cfg.contact.projection_position_tolerance_m, vt = cfg.contact.projection_velocity_tolerance_mps;
  if (std::abs(k.tip.y() - cfg.ground_height_m) > pt || std::abs(tv.y()) > vt) return true;
  if (phase == Phase::kStick && (std::abs(k.tip.x() - anchor.x()) > pt || std::abs(tv.x()) > vt)) return true;
  return false;
}

double LegDynamics::slide_normal_gain(const LegState& st, double sigma) const {
  model::Data w;
  model::forward_dynamics_flight<double>(m, st.q, st.v, Vec3::Zero(), w);
  return w.tip_inverse_inertia.row(1).dot(Vec2(-sigma * m.config.friction_coefficient, 1.0));
}

ContactMode LegDynamics::contact_mode(const LegState& st, bool tangential_rest, double sigma) const {
  Eval e;
  drive(st.q, st.v, e);
  model::Data w;
  model::forward_dynamics_flight<double>(m, st.q, st.v, Vec3(0.0, e.tau[0], e.tau[1]), w);
  const Vec2 a_tip = w.kin.J_tip * w.a + w.kin.Jdot_v_tip;  // with no ground force
  const model::Mat2& G = w.tip_inverse_inertia;
  if (a_tip.y() >= 0.0) return ContactMode::kFree;
  const double mu = m.config.friction_coefficient;
  auto slide_consistent = [&](double sg) {  // f = f_n (-sg mu, 1), f_n = -a_n / gain > 0
    const Vec2 dir(-sg * mu, 1.0);
    const double gain = G.row(1).dot(dir);
    if (!(gain > 0.0)) return false;
    const double f_n = -a_tip.y() / gain;
    return !tangential_rest || sg * (a_tip.x() + G.row(0).dot(dir) * f_n) > 0.0;
  };
  if (!tangential_rest) return slide_consistent(sigma) ? ContactMode::kSlide : ContactMode::kJam;
  const Vec2 f_stick = -G.inverse() * a_tip;
  if (f_stick.y() >= 0.0 && std::abs(f_stick.x()) <= mu * f_stick.y()) return ContactMode::kStick;
  if (slide_consistent(-1.0)) return ContactMode::kSlideNegative;
  if (slide_consistent(1.0)) return ContactMode::kSlidePositive;
  return ContactMode::kJam;
}

model::ImpactResult LegDynamics::impact(const LegState& s) const {
  switch (cfg.contact.impact_map) {
    case ImpactMap::kCoulomb: return model::impact_coulomb(m, s.q, s.v, m.config.friction_coefficient);
    case ImpactMap::kSticking: return model::impact_sticking(m, s.q, s.v);
    case ImpactMap::kVerticalImpulse: return model::impact_vertical_impulse(m, s.q, s.v);
  }
  return {};
}

}  // namespace springbok::sim::detail
