#include "springbok/offline_opt/landing.hpp"

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "springbok/model/actuator.hpp"
#include "springbok/model/autodiff.hpp"
#include "springbok/offline_opt/leg_bounds.hpp"
#include "springbok/offline_opt/ocp_solve.hpp"
#include "springbok/model/battery.hpp"
#include "springbok/model/config_hash.hpp"
#include "springbok/model/impact.hpp"
#include "landing_derivatives.hpp"

namespace springbok::offline_opt {

namespace {
using VecX = Eigen::Matrix<double, kLandingNx, 1>;
using VecW = Eigen::Matrix<double, kLandingNw, 1>;
constexpr double kInf = sqp::kInfinity;
constexpr int kNq = kNumLandingQuantities;
constexpr int kNout = 1 + kLandingNx + kNq;  // [cost; next state (scaled); quantities]

template <class S>
Eigen::Matrix<S, kLandingNw, 1> unscaled(const Eigen::Matrix<S, kLandingNw, 1>& w) {
  Eigen::Matrix<S, kLandingNw, 1> out;
  for (int i = 0; i < kLandingNw; ++i) out[i] = w[i] * S(kLandingScale[i]);
  return out;
}

LandingGains read_gains(const model::StrictNode& n) {
  LandingGains g;
  g.q_landing_rad = n.numbers<2>("q_landing_rad");
  g.kp_nm_per_rad = n.numbers<2>("kp_nm_per_rad", model::Bound::kNonNegative);
  g.kd_nm_s_per_rad = n.numbers<2>("kd_nm_s_per_rad", model::Bound::kNonNegative);
  return g;
}

// Closed-loop stance terms: drive currents, generalised torque, a and f into d.
template <class S>
void closed_loop(const model::Model& m, const Eigen::Matrix<S, kLandingNw, 1>& w, model::DataTpl<S>& d,
                 model::Vec2T<S>& iq) {
  const model::Vec3T<S> q = w.template segment<3>(0), v = w.template segment<3>(3);
  model::Vec3T<S> tau;
  tau[0] = S(0.0);
  for (int j = 0; j < 2; ++j) {
    const S tau_cmd = w[8 + j] * (w[6 + j] - q[1 + j]) - w[10 + j] * v[1 + j];
    // What the drive does with a commanded link torque (sim/, the MIT command): i_q by
    // Kt and the gear alone; friction and rotor inertia then act on the joint.
    iq[j] = model::current_for_torque<S>(m, j, tau_cmd, S(0.0), S(0.0));
    tau[1 + j] = model::torque_for_current<S>(m, j, iq[j], v[1 + j], S(0.0));
  }
  model::forward_dynamics_stance<S>(m, q, v, tau, d);
}
}  // namespace

namespace {
// Ceilings of the landing problem's values (docs/config.md): far above any landing of
// this leg class, so that only a typo is refused before the solve it would spoil.
constexpr double kMaxBrakingDurationS = 5.0;  // the leg is at rest within a second
constexpr double kMaxFrictionCoefficient = 2.0;  // the leg config's ceiling
constexpr double kMaxKpNmPerRad = 10000.0;       // the drive ranges' ceilings (firmware.yaml)
constexpr double kMaxKdNmSPerRad = 100.0;
// The objective is the regenerated energy, tens of joules; a weight of 1000 makes a
// regularisation outweigh it by orders of magnitude (and 1e308 overflows the cost).
constexpr double kMaxCostWeight = 1000.0;
constexpr double kMaxImpactVelocityMps = 10.0;
}  // namespace

LandingSettings read_landing_settings(const model::StrictNode& root, const model::Model* leg) {
  LandingSettings s;
  const auto h = root.child("horizon");
  s.intervals = h.integer("intervals", 4, kMaxLandingIntervals);
  s.duration_s = h.number("duration_s", model::Bound::kPositive, kMaxBrakingDurationS, "s");
  const auto lim = root.child("limits");
  s.design_friction_coefficient =
      lim.number("design_friction_coefficient", model::Bound::kPositive, kMaxFrictionCoefficient, "");
  s.position_margin_rad = lim.number("position_margin_rad", model::Bound::kNonNegative);
  s.min_joint_height_m = lim.number("min_joint_height_m", model::Bound::kNonNegative);
  s.design_current_fraction = lim.number_in("design_current_fraction", 0.0, 1.0);
  s.rest_velocity_si = lim.number("rest_velocity_si", model::Bound::kPositive, 1.0, "m/s, rad/s");
  const std::string bend = lim.string("knee_bend", {"positive", "negative", "either"});
  s.knee_bend_sign = bend == "positive" ? 1 : bend == "negative" ? -1 : 0;
  if (leg) check_limits_against_leg(lim, *leg, s.position_margin_rad, s.min_joint_height_m, s.knee_bend_sign);
  // Gains free within the bounds (an empty range, as [0, 0], leaves no impedance to
  // choose) and up to the drive ranges' ceilings (firmware.yaml, docs/config.md).
  s.kp_bounds = lim.interval("kp_bounds_nm_per_rad", model::Bound::kNonNegative);
  s.kd_bounds = lim.interval("kd_bounds_nm_s_per_rad", model::Bound::kNonNegative);
  if (s.kp_bounds[1] > kMaxKpNmPerRad)
    lim.fail("kp_bounds_nm_per_rad", "expected an upper bound of at most " + std::to_string(kMaxKpNmPerRad));
  if (s.kd_bounds[1] > kMaxKdNmSPerRad)
    lim.fail("kd_bounds_nm_s_per_rad", "expected an upper bound of at most " + std::to_string(kMaxKdNmSPerRad));
  s.stance_tip_x_from_hip_m = root.child("stance").number("tip_x_from_hip_m");
  s.constrain_stance_tip_x = true;
  const auto c = root.child("cost");
  s.positive_part_smoothing_w =
      c.number("positive_part_smoothing_w", model::Bound::kPositive, kMaxCostWeight, "W");
  s.w_impact_loss = c.number("impact_loss", model::Bound::kNonNegative, kMaxCostWeight, "");
  s.w_kp = c.number("kp", model::Bound::kNonNegative, kMaxCostWeight, "");
  s.w_kd = c.number("kd", model::Bound::kNonNegative, kMaxCostWeight, "");
  s.w_terminal_velocity =
      c.number("terminal_velocity", model::Bound::kNonNegative, kMaxCostWeight, "");
  const auto st = root.child("starts");
  for (const std::string& name : st.keys()) s.starts.push_back({name, read_gains(st.child(name))});
  if (s.starts.empty()) root.fail("starts", "at least one start");
  const auto t = root.child("table");
  const auto range = t.interval("impact_velocity_range_mps", model::Bound::kPositive, /*strict=*/false);
  if (range[1] > kMaxImpactVelocityMps)
    t.fail("impact_velocity_range_mps", "expected speeds of at most " + std::to_string(kMaxImpactVelocityMps) +
                                            " m/s (a drop of about 5 m), got an upper bound of " +
                                            std::to_string(range[1]) + " m/s");
  s.table_v_min_mps = range[0];
  s.table_v_max_mps = range[1];
  s.table_v_step_mps = t.number("impact_velocity_step_mps", model::Bound::kPositive);
  const double entries = landing_table_entry_count(s);
  if (!(entries <= kMaxLandingTableEntries)) {
    std::ostringstream why;
    why << "expected a step giving at most " << kMaxLandingTableEntries << " table entries (each is one solve of a few "
        << "seconds) over [" << s.table_v_min_mps << ", " << s.table_v_max_mps << "] m/s, i.e. >= "
        << (s.table_v_max_mps - s.table_v_min_mps) / (kMaxLandingTableEntries - 1) << " m/s; got " << s.table_v_step_mps
        << " m/s (" << entries << " entries)";
    t.fail("impact_velocity_step_mps", why.str());
  }
  const auto r = root.child("robustness");
  s.robustness_velocity_fraction = r.number_in("impact_velocity_fraction", 0.0, 0.5);
  const auto so = root.child("solver");
  s.tolerance = so.number("tolerance", model::Bound::kPositive, 1.0, "");
  s.max_iterations = so.integer("max_iterations", 1, 100000);
  s.baseline = read_gains(root.child("baseline"));
  return s;
}

LandingSettings load_landing_settings(const std::string& path, const model::Model* leg) {
  LandingSettings s = model::read_strict(model::StrictDocument::from_file(path),
                                         [&](const model::StrictNode& root) { return read_landing_settings(root, leg); });
  s.source = path;
  return s;
}

std::uint64_t landing_settings_hash(const LandingSettings& s) {
  model::Fingerprint f;
  auto gains = [&](const LandingGains& g) {
    for (int j = 0; j < 2; ++j) f.add(g.q_landing_rad[j]).add(g.kp_nm_per_rad[j]).add(g.kd_nm_s_per_rad[j]);
  };
  f.add(s.intervals).add(s.duration_s).add(s.design_friction_coefficient).add(s.position_margin_rad);
  f.add(s.min_joint_height_m).add(s.design_current_fraction).add(s.rest_velocity_si).add(s.knee_bend_sign);
  f.add(s.kp_bounds[0]).add(s.kp_bounds[1]).add(s.kd_bounds[0]).add(s.kd_bounds[1]);
  f.add(s.stance_tip_x_from_hip_m).add(s.constrain_stance_tip_x ? 1 : 0);
  f.add(s.positive_part_smoothing_w).add(s.w_impact_loss).add(s.w_kp).add(s.w_kd).add(s.w_terminal_velocity);
  for (const auto& st : s.starts) f.add(st.name), gains(st.gains);
  f.add(s.table_v_min_mps).add(s.table_v_max_mps).add(s.table_v_step_mps).add(s.robustness_velocity_fraction);
  f.add(s.tolerance).add(s.max_iterations);
  gains(s.baseline);
  return f.value();
}

double landing_table_entry_count(const LandingSettings& s) {
  // In double before any rounding to int: a tiny step must not overflow it.
  return std::floor((s.table_v_max_mps - s.table_v_min_mps) / s.table_v_step_mps + 0.5) + 1.0;
}

std::vector<double> landing_table_velocities(const LandingSettings& s) {
  const double entries = landing_table_entry_count(s);
  if (!(entries >= 1.0 && entries <= kMaxLandingTableEntries)) {
    std::ostringstream why;
    why << "landing table: " << entries << " entries, expected 1 .. " << kMaxLandingTableEntries;
    throw std::invalid_argument(why.str());
  }
  const int n = static_cast<int>(entries) - 1;
  std::vector<double> v;
  for (int i = 0; i <= n; ++i) v.push_back(s.table_v_min_mps + i * s.table_v_step_mps);
  return v;
}

void check_impact_velocity(const LandingSettings& s, double v) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw std::invalid_argument("impact velocity " + std::to_string(v) + " m/s: expected > 0 (the downward speed)");
  if (v > s.table_v_max_mps * (1.0 + 1e-12))
    throw std::invalid_argument("impact velocity " + std::to_string(v) + " m/s: above the landing table's range (max " +
                                std::to_string(s.table_v_max_mps) + " m/s in " + s.source + ")");
}

template <class S>
Eigen::Matrix<S, kNumLandingQuantities, 1> landing_node_quantities(const model::Model& m, const LandingSettings& s,
                                                                   double V, const Eigen::Matrix<S, kLandingNw, 1>& w) {
  model::DataTpl<S> d;
  model::Vec2T<S> iq;
  closed_loop<S>(m, w, d, iq);
  const model::Vec3T<S> q = w.template segment<3>(0), v = w.template segment<3>(3);
  const S mu(s.design_friction_coefficient);
  Eigen::Matrix<S, kNq, 1> out;
  const model::Vec2T<S> f = d.contact_force;
  out[kLqForceZ] = f[1];
  out[kLqConePlus] = f[0] - mu * f[1];
  out[kLqConeMinus] = -f[0] - mu * f[1];
  out[kLqCurrentHip] = iq[0];
  out[kLqCurrentKnee] = iq[1];
  out[kLqKneeHeight] = d.kin.knee[1];
  S p = S(0.0);
  for (int j = 0; j < 2; ++j) p += model::battery_power_w<S>(m.config.actuators[j], iq[j], S(0.0), v[1 + j]);
  out[kLqBatteryPower] = p;
  out[kLqRegenPower] = smooth_positive_part<S>(p, s.positive_part_smoothing_w);
  out[kLqLandingHip] = q[1] - w[6];
  out[kLqLandingKnee] = q[2] - w[7];
  out[kLqTipHeight] = d.kin.tip[1];
  out[kLqTipX] = d.kin.tip[0] - d.kin.hip[0];
  model::Vec3T<S> v_plus;
  model::Vec2T<S> impulse;
  S energy_lost;
  sticking_impact<S>(d, V, v_plus, impulse, energy_lost);
  out[kLqImpactVz] = v[0] - v_plus[0];
  out[kLqImpactVhip] = v[1] - v_plus[1];
  out[kLqImpactVknee] = v[2] - v_plus[2];
  out[kLqImpulseConePlus] = impulse[0] - mu * impulse[1];
  out[kLqImpulseConeMinus] = -impulse[0] - mu * impulse[1];
  out[kLqImpactLoss] = energy_lost;
  Eigen::Matrix<S, kLandingNw, 1> w_rest = w;
  w_rest.template segment<3>(3).setZero();
  model::DataTpl<S> d_rest;
  model::Vec2T<S> iq_rest;
  closed_loop<S>(m, w_rest, d_rest, iq_rest);
  out[kLqRestAccelKnee] = d_rest.a[2];
  return out;
}
template Eigen::Matrix<double, kNumLandingQuantities, 1> landing_node_quantities<double>(const model::Model&,
                                                                                         const LandingSettings&, double,
                                                                                         const VecW&);

template <class S>
Eigen::Matrix<S, kLandingNx, 1> landing_rk4_step(const model::Model& m, const Eigen::Matrix<S, kLandingNw, 1>& w,
                                                 const S& dt) {
  auto rate = [&](const Eigen::Matrix<S, kLandingNx, 1>& x) {
    Eigen::Matrix<S, kLandingNw, 1> wx = w;
    wx.template head<kLandingNx>() = x;
    model::DataTpl<S> d;
    model::Vec2T<S> iq;
    closed_loop<S>(m, wx, d, iq);
    Eigen::Matrix<S, kLandingNx, 1> r;
    r << x.template segment<3>(3), d.a;
    return r;
  };
  const Eigen::Matrix<S, kLandingNx, 1> x = w.template head<kLandingNx>();
  const S h2 = dt / S(2.0);
  const Eigen::Matrix<S, kLandingNx, 1> k1 = rate(x);
  const Eigen::Matrix<S, kLandingNx, 1> k2 = rate(x + h2 * k1);
  const Eigen::Matrix<S, kLandingNx, 1> k3 = rate(x + h2 * k2);
  const Eigen::Matrix<S, kLandingNx, 1> k4 = rate(x + dt * k3);
  return x + (dt / S(6.0)) * (k1 + S(2.0) * k2 + S(2.0) * k3 + k4);
}
template VecX landing_rk4_step<double>(const model::Model&, const VecW&, const double&);

namespace {
// [cost; next state; quantities] of stage k from solver (scaled) w.
template <class S>
Eigen::Matrix<S, kNout, 1> stage_outputs(const model::Model& m, const LandingSettings& s, double V, int k,
                                         const Eigen::Matrix<S, kLandingNw, 1>& w_scaled) {
  const Eigen::Matrix<S, kLandingNw, 1> w = unscaled<S>(w_scaled);
  const auto nq = landing_node_quantities<S>(m, s, V, w);
  Eigen::Matrix<S, kNout, 1> y;
  const int N = s.intervals;
  const double weight = (k == 0 || k == N) ? 0.5 : 1.0;  // trapezoid over the nodes
  S cost = S(-weight * s.dt()) * nq[kLqRegenPower];
  if (k == 0) {
    cost += S(s.w_impact_loss) * nq[kLqImpactLoss];
    for (int j = 0; j < 2; ++j) cost += S(s.w_kp) * w[8 + j] * w[8 + j] + S(s.w_kd) * w[10 + j] * w[10 + j];
  }
  if (k == N) cost += S(s.w_terminal_velocity) * w.template segment<3>(3).squaredNorm();
  y[0] = cost / S(kLandingCostScale);
  if (k < N) {
    const Eigen::Matrix<S, kLandingNx, 1> next = landing_rk4_step<S>(m, w, S(s.dt()));
    for (int i = 0; i < kLandingNx; ++i) y[1 + i] = next[i] / S(kLandingScale[i]);
  } else {
    for (int i = 0; i < kLandingNx; ++i) y[1 + i] = S(0.0);
  }
  for (int i = 0; i < kNq; ++i) y[1 + kLandingNx + i] = nq[i];
  return y;
}

VecW stack(sqp::ConstVec x, sqp::ConstVec p) {
  VecW w;
  w << x, p;
  return w;
}
}  // namespace

LandingOcp::LandingOcp(const model::Model& model, const LandingSettings& settings, double impact_velocity_mps)
    : model_(model), terms_(model::leg_terms_parameters(model)), s_(settings), v_impact_(impact_velocity_mps) {
  rows_ = {kLqForceZ, kLqConePlus, kLqConeMinus, kLqCurrentHip, kLqCurrentKnee, kLqKneeHeight};
  first_rows_ = rows_;
  for (int r : {kLqLandingHip, kLqLandingKnee, kLqTipHeight, kLqImpactVz, kLqImpactVhip, kLqImpactVknee,
                kLqImpulseConePlus, kLqImpulseConeMinus})
    first_rows_.push_back(r);
  // The foot stays where it touches down (rigid stance, the tip held through braking),
  // so touching down at the stance tip x puts the leg on the thrust's start-pose family.
  if (s_.constrain_stance_tip_x) first_rows_.push_back(kLqTipX);
  last_rows_ = rows_;
  last_rows_.push_back(kLqRestAccelKnee);
  set_start(s_.starts.empty() ? s_.baseline : s_.starts.front().gains);
}

void LandingOcp::set_start(const LandingGains& g) {
  start_ = g;
  guess_ = landing_rollout(model_, s_, v_impact_, g);
}

const std::vector<int>& LandingOcp::constrained_quantities(int stage) const {
  return stage == 0 ? first_rows_ : stage == num_stages() ? last_rows_ : rows_;
}

sqp::StageDimensions LandingOcp::dimensions(int stage) const {
  return {kLandingNx, 0, static_cast<int>(constrained_quantities(stage).size())};
}

void LandingOcp::stage_bounds(int stage, sqp::Vec x_lo, sqp::Vec x_hi, sqp::Vec, sqp::Vec, sqp::Vec g_lo,
                              sqp::Vec g_hi) const {
  x_lo.setConstant(-kInf);
  x_hi.setConstant(kInf);
  set_configuration_bounds(model_, s_.min_joint_height_m, s_.position_margin_rad, x_lo, x_hi);
  // The knee bent one way throughout (the take-off's way: Recover then never straightens
  // the loaded leg), the position margin also from straight.
  if (s_.knee_bend_sign > 0) x_lo[2] = s_.position_margin_rad;
  if (s_.knee_bend_sign < 0) x_hi[2] = -s_.position_margin_rad;
  if (stage == num_stages()) {  // at rest at the end
    x_lo.segment<3>(3).setConstant(-s_.rest_velocity_si);
    x_hi.segment<3>(3).setConstant(s_.rest_velocity_si);
  }
  for (int i = 0; i < kLandingNx; ++i) {
    if (sqp::is_finite_bound(x_lo[i])) x_lo[i] /= kLandingScale[i];
    if (sqp::is_finite_bound(x_hi[i])) x_hi[i] /= kLandingScale[i];
  }
  const auto& rows = constrained_quantities(stage);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    double lo = -kInf, hi = kInf;
    switch (rows[r]) {
      case kLqForceZ: lo = 0.0; break;
      case kLqConePlus: case kLqConeMinus: case kLqImpulseConePlus: case kLqImpulseConeMinus: hi = 0.0; break;
      case kLqCurrentHip: case kLqCurrentKnee:
        hi = s_.design_current_fraction * model::current_limit_a(model_, rows[r] == kLqCurrentHip ? 0 : 1);
        lo = -hi;
        break;
      case kLqKneeHeight: lo = s_.min_joint_height_m; break;
      case kLqTipX: lo = hi = s_.stance_tip_x_from_hip_m; break;
      default: lo = hi = 0.0; break;  // the impact equalities, the static equilibrium at the end
    }
    g_lo[r] = lo;
    g_hi[r] = hi;
  }
}

void LandingOcp::parameter_bounds(sqp::Vec p_lo, sqp::Vec p_hi) const {
  for (int j = 0; j < 2; ++j) {
    const auto& joint = model_.config.joints[j];
    p_lo[j] = joint.position_min_rad + s_.position_margin_rad;
    p_hi[j] = joint.position_max_rad - s_.position_margin_rad;
    if (j == 1 && s_.knee_bend_sign > 0) p_lo[j] = s_.position_margin_rad;
    if (j == 1 && s_.knee_bend_sign < 0) p_hi[j] = -s_.position_margin_rad;
    p_lo[2 + j] = s_.kp_bounds[0] / kLandingScale[8 + j];
    p_hi[2 + j] = s_.kp_bounds[1] / kLandingScale[8 + j];
    p_lo[4 + j] = s_.kd_bounds[0] / kLandingScale[10 + j];
    p_hi[4 + j] = s_.kd_bounds[1] / kLandingScale[10 + j];
  }
}

void LandingOcp::initial_guess(int stage, sqp::Vec x, sqp::Vec) const {
  for (int i = 0; i < kLandingNx; ++i) x[i] = guess_[stage][i] / kLandingScale[i];
}

void LandingOcp::initial_parameters(sqp::Vec p) const {
  for (int j = 0; j < 2; ++j) {
    p[j] = start_.q_landing_rad[j];
    p[2 + j] = start_.kp_nm_per_rad[j] / kLandingScale[8 + j];
    p[4 + j] = start_.kd_nm_s_per_rad[j] / kLandingScale[10 + j];
  }
}

bool LandingOcp::evaluate(int stage, sqp::ConstVec x, sqp::ConstVec, sqp::ConstVec p, double& cost, sqp::Vec next_state,
                          sqp::Vec path) {
  const auto y = stage_outputs<double>(model_, s_, v_impact_, stage, stack(x, p));
  cost = y[0];
  if (stage < num_stages()) next_state = y.segment<kLandingNx>(1);
  const auto& rows = constrained_quantities(stage);
  for (std::size_t r = 0; r < rows.size(); ++r) path[r] = y[1 + kLandingNx + rows[r]];
  return y.allFinite();
}

bool LandingOcp::fast_derivatives(int stage, sqp::ConstVec x, sqp::ConstVec p, double cost_weight,
                                  const sqp::ConstVec* dynamics_weights, const sqp::ConstVec* path_weights,
                                  sqp::Vec cost_gradient, sqp::Mat dynamics_jacobian, sqp::Mat path_jacobian,
                                  sqp::Mat* hessian) const {
  const bool with_hessian = hessian != nullptr;
  Eigen::Matrix<double, kNq, 1> weights = Eigen::Matrix<double, kNq, 1>::Zero();
  const auto& rows = constrained_quantities(stage);
  if (with_hessian)
    for (std::size_t r = 0; r < rows.size(); ++r) weights[rows[r]] = (*path_weights)[r];
  VecX dyn_weights = VecX::Zero();
  if (with_hessian && stage < num_stages()) dyn_weights = *dynamics_weights;
  LandingStageDerivatives d;
  landing_stage_derivatives(model_, terms_, s_, v_impact_, stage, stack(x, p), cost_weight, dyn_weights, weights,
                            with_hessian, d);
  cost_gradient = d.cost_gradient;
  if (stage < num_stages()) dynamics_jacobian = d.dynamics_jacobian;
  for (std::size_t r = 0; r < rows.size(); ++r) path_jacobian.row(r) = d.quantity_jacobian.row(rows[r]);
  if (with_hessian) *hessian = d.hessian;
  return d.cost_gradient.allFinite() && d.dynamics_jacobian.allFinite() && d.quantity_jacobian.allFinite() &&
         (!with_hessian || d.hessian.allFinite());
}

bool LandingOcp::evaluate_derivatives(int stage, sqp::ConstVec x, sqp::ConstVec, sqp::ConstVec p, sqp::Vec cost_gradient,
                                      sqp::Mat dynamics_jacobian, sqp::Mat path_jacobian) {
  if (path_ == sqp::DerivativePath::kFast)
    return fast_derivatives(stage, x, p, 0.0, nullptr, nullptr, cost_gradient, dynamics_jacobian, path_jacobian, nullptr);
  Eigen::Matrix<double, kNout, 1> y;
  Eigen::Matrix<double, kNout, kLandingNw> J;
  model::ad::jacobian<kNout, kLandingNw>([&](const auto& w) { return stage_outputs(model_, s_, v_impact_, stage, w); },
                                         stack(x, p), y, J);
  cost_gradient = J.row(0).transpose();
  if (stage < num_stages()) dynamics_jacobian = J.middleRows<kLandingNx>(1);
  const auto& rows = constrained_quantities(stage);
  for (std::size_t r = 0; r < rows.size(); ++r) path_jacobian.row(r) = J.row(1 + kLandingNx + rows[r]);
  return J.allFinite();
}

bool LandingOcp::evaluate_hessian(int stage, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec p, double cost_weight,
                                  sqp::ConstVec dynamics_weights, sqp::ConstVec path_weights, sqp::Mat hessian) {
  // The second-order pass yields the first derivatives too: one implementation of both.
  Eigen::Matrix<double, kLandingNw, 1> cost_gradient;
  Eigen::Matrix<double, Eigen::Dynamic, kLandingNw, 0, kLandingNx, kLandingNw> dynamics_jacobian(
      stage < num_stages() ? kLandingNx : 0, kLandingNw);
  Eigen::Matrix<double, Eigen::Dynamic, kLandingNw, 0, kNq, kLandingNw> path_jacobian(dimensions(stage).path_constraints,
                                                                                     kLandingNw);
  return evaluate_derivatives_and_hessian(stage, x, u, p, cost_weight, dynamics_weights, path_weights, cost_gradient,
                                          dynamics_jacobian, path_jacobian, hessian);
}

bool LandingOcp::evaluate_derivatives_and_hessian(int stage, sqp::ConstVec x, sqp::ConstVec, sqp::ConstVec p,
                                                  double cost_weight, sqp::ConstVec dynamics_weights,
                                                  sqp::ConstVec path_weights, sqp::Vec cost_gradient,
                                                  sqp::Mat dynamics_jacobian, sqp::Mat path_jacobian, sqp::Mat hessian) {
  if (path_ == sqp::DerivativePath::kFast)
    return fast_derivatives(stage, x, p, cost_weight, &dynamics_weights, &path_weights, cost_gradient,
                            dynamics_jacobian, path_jacobian, &hessian);
  Eigen::Matrix<double, kNout, 1> wts = Eigen::Matrix<double, kNout, 1>::Zero();
  wts[0] = cost_weight;
  if (stage < num_stages()) wts.segment<kLandingNx>(1) = dynamics_weights;
  const auto& rows = constrained_quantities(stage);
  for (std::size_t r = 0; r < rows.size(); ++r) wts[1 + kLandingNx + rows[r]] = path_weights[r];
  Eigen::Matrix<double, kNout, 1> y;
  Eigen::Matrix<double, kNout, kLandingNw> J;
  Eigen::Matrix<double, kLandingNw, kLandingNw> H;
  model::ad::jacobian_and_weighted_hessian<kNout, kLandingNw>(
      [&](const auto& w) { return stage_outputs(model_, s_, v_impact_, stage, w); }, stack(x, p), wts, y, J, H);
  cost_gradient = J.row(0).transpose();
  if (stage < num_stages()) dynamics_jacobian = J.middleRows<kLandingNx>(1);
  for (std::size_t r = 0; r < rows.size(); ++r) path_jacobian.row(r) = J.row(1 + kLandingNx + rows[r]);
  hessian = H;
  return J.allFinite() && hessian.allFinite();
}

LandingGains LandingOcp::gains_of(const Eigen::VectorXd& z) const {
  const sqp::OcpLayout layout(*this);
  LandingGains g;
  for (int j = 0; j < 2; ++j) {
    g.q_landing_rad[j] = z[layout.p_offset + j];
    g.kp_nm_per_rad[j] = z[layout.p_offset + 2 + j] * kLandingScale[8 + j];
    g.kd_nm_s_per_rad[j] = z[layout.p_offset + 4 + j] * kLandingScale[10 + j];
  }
  return g;
}

std::vector<VecX> LandingOcp::states_of(const Eigen::VectorXd& z) const {
  const sqp::OcpLayout layout(*this);
  std::vector<VecX> out;
  for (int k = 0; k <= num_stages(); ++k) {
    VecX x = z.segment<kLandingNx>(layout.stages[k].x_offset);
    for (int i = 0; i < kLandingNx; ++i) x[i] *= kLandingScale[i];
    out.push_back(x);
  }
  return out;
}

namespace {
VecW physical_w(const VecX& x, const LandingGains& g) {
  VecW w;
  w << x, g.q_landing_rad[0], g.q_landing_rad[1], g.kp_nm_per_rad[0], g.kp_nm_per_rad[1], g.kd_nm_s_per_rad[0],
      g.kd_nm_s_per_rad[1];
  return w;
}
}  // namespace

std::vector<VecX> landing_rollout(const model::Model& m, const LandingSettings& s, double V, const LandingGains& g,
                                  int substeps) {
  model::Vec3 q(0.0, g.q_landing_rad[0], g.q_landing_rad[1]);
  model::Kinematics k;
  model::forward_kinematics<double>(m, q, model::Vec3::Zero(), k);
  q[0] = -k.tip.y();
  const model::ImpactResult imp = model::impact_sticking(m, q, model::Vec3(-V, 0.0, 0.0));
  std::vector<VecX> out;
  VecX x;
  x << q, imp.v_plus;
  out.push_back(x);
  const double h = s.dt() / substeps;
  for (int n = 0; n < s.intervals; ++n) {
    for (int i = 0; i < substeps; ++i) x = landing_rk4_step<double>(m, physical_w(x, g), h);
    out.push_back(x);
  }
  return out;
}

LandingEvaluation evaluate_landing(const model::Model& m, const LandingSettings& s, double V, const LandingGains& g,
                                   int substeps) {
  LandingEvaluation e;
  e.impact_velocity_mps = V;
  const auto xs = landing_rollout(m, s, V, g, substeps);
  const model::ImpactResult imp = model::impact_sticking(m, xs[0].head<3>(), model::Vec3(-V, 0.0, 0.0));
  e.impulse_ns = {imp.impulse_ns.x(), imp.impulse_ns.y()};
  e.impact_loss_j = imp.energy_lost_j;
  e.impulse_cone_ratio = std::abs(imp.impulse_ns.x()) / imp.impulse_ns.y();
  e.touchdown_tip_x_from_hip_m = landing_node_quantities<double>(m, s, V, physical_w(xs[0], g))[kLqTipX];
  e.min_normal_force_n = e.min_knee_height_m = e.min_hip_height_m = std::numeric_limits<double>::infinity();
  e.min_q_rad = {e.min_normal_force_n, e.min_normal_force_n};
  e.max_q_rad = {-e.min_normal_force_n, -e.min_normal_force_n};
  const int N = s.intervals;
  for (int k = 0; k <= N; ++k) {
    const auto nq = landing_node_quantities<double>(m, s, V, physical_w(xs[k], g));
    // Node k of the solver grid is sample k * 1 of the rollout: the trapezoid on nodes.
    const double wt = (k == 0 || k == N) ? 0.5 : 1.0;
    e.regen_energy_j += wt * s.dt() * std::max(nq[kLqBatteryPower], 0.0);
    // The limits, at every node (the cone ratio with mu_d's rows undone).
    model::DataTpl<double> d;
    model::Vec2 iq;
    closed_loop<double>(m, physical_w(xs[k], g), d, iq);
    e.max_force_cone_ratio = std::max(e.max_force_cone_ratio, std::abs(d.contact_force.x()) / std::max(d.contact_force.y(), 1e-9));
    e.min_normal_force_n = std::min(e.min_normal_force_n, d.contact_force.y());
    for (int j = 0; j < 2; ++j) e.max_abs_iq_joint_a[j] = std::max(e.max_abs_iq_joint_a[j], std::abs(iq[j]));
    e.max_abs_iq_a = std::max(e.max_abs_iq_joint_a[0], e.max_abs_iq_joint_a[1]);
    e.min_knee_height_m = std::min(e.min_knee_height_m, d.kin.knee.y());
    e.min_hip_height_m = std::min(e.min_hip_height_m, xs[k][0]);
    for (int j = 0; j < 2; ++j) {
      e.min_q_rad[j] = std::min(e.min_q_rad[j], xs[k][1 + j]);
      e.max_q_rad[j] = std::max(e.max_q_rad[j], xs[k][1 + j]);
    }
  }
  e.final_speed_si = xs.back().tail<3>().cwiseAbs().maxCoeff();
  e.final_rest_accel_knee_radps2 = landing_node_quantities<double>(m, s, V, physical_w(xs.back(), g))[kLqRestAccelKnee];
  const double mu = m.config.friction_coefficient;
  auto fail = [&](const std::string& what) {
    if (e.first_violation.empty()) e.first_violation = what;
  };
  if (e.impulse_cone_ratio > mu) fail("impact impulse outside the friction cone (slip at impact)");
  if (e.max_force_cone_ratio > mu) fail("contact force outside the friction cone (slip)");
  if (e.min_normal_force_n < 0.0) fail("normal force negative (lift-off)");
  for (int j = 0; j < 2; ++j)
    if (e.max_abs_iq_joint_a[j] > model::current_limit_a(m, j))
      fail(std::string(j == 0 ? "hip" : "knee") + " current above its drive's peak");
  if (e.min_knee_height_m <= 0.0) fail("knee on the ground");
  if (e.min_hip_height_m <= 0.0) fail("hip on the ground");
  for (int j = 0; j < 2; ++j) {
    if (e.min_q_rad[j] < m.config.joints[j].position_min_rad || e.max_q_rad[j] > m.config.joints[j].position_max_rad)
      fail(std::string(j == 0 ? "hip" : "knee") + " end stop reached");
  }
  if (e.final_speed_si > 0.1) fail("not at rest at the end of the horizon");
  e.within_real_limits = e.first_violation.empty();
  return e;
}

LandingResult solve_landing_from(const model::Model& m, const LandingSettings& s, double V, const LandingStart& start,
                                 LandingSolver solver, std::ostream* log) {
  LandingResult r;
  r.solver = solver == LandingSolver::kIpopt ? "ipopt" : "sqp";
  LandingOcp ocp(m, s, V);
  ocp.set_start(start.gains);
  const auto t0 = std::chrono::steady_clock::now();
  if (log) *log << "landing: start '" << start.name << "', " << r.solver << ", " << s.intervals << " intervals of "
                << s.dt() * 1e3 << " ms, impact velocity " << V << " m/s\n";
  OcpSolveOptions options;
  options.tolerance = s.tolerance;
  options.max_iterations = s.max_iterations;
  options.log = log;
  const OcpSolveReport res = solve_ocp(ocp, solver == LandingSolver::kIpopt ? SolverChoice::kIpopt : SolverChoice::kSqp, options);
  r.converged = res.converged;
  r.acceptable = res.acceptable;
  r.status = res.status;
  r.iterations = res.iterations;
  r.objective = res.objective;
  r.z = res.z;
  r.lambda = res.lambda;
  r.bound_multipliers = res.bound_multipliers;
  r.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.total_iterations = r.iterations;
  if (r.z.size() > 0) {
    r.gains = ocp.gains_of(r.z);
    r.states = ocp.states_of(r.z);
    r.predicted = evaluate_landing(m, s, V, r.gains);
  }
  r.objective *= kLandingCostScale;
  r.starts.push_back({start.name, r.converged, r.acceptable, r.status, r.iterations, r.solve_time_s, r.objective, r.gains});
  r.best_start = 0;
  if (log)
    *log << "landing: start '" << start.name << "': " << r.status << ", " << r.iterations << " iterations, objective "
         << r.objective << " J, regen " << r.predicted.regen_energy_j << " J\n";
  return r;
}

LandingResult solve_landing(const model::Model& m, const LandingSettings& s, double V, LandingSolver solver,
                            std::ostream* log) {
  check_impact_velocity(s, V);
  LandingResult best;
  std::vector<LandingStartReport> reports;
  int total = 0;
  double time = 0;
  for (std::size_t i = 0; i < s.starts.size(); ++i) {
    LandingResult r = solve_landing_from(m, s, V, s.starts[i], solver, log);
    reports.push_back(r.starts.front());
    total += r.iterations;
    time += r.solve_time_s;
    // Rank: converged before acceptable before failed; then the lower objective.
    auto rank = [](const LandingResult& x) { return x.converged ? 2 : x.acceptable ? 1 : 0; };
    const bool better = i == 0 || rank(r) > rank(best) || (rank(r) == rank(best) && rank(r) > 0 && r.objective < best.objective);
    if (better) {
      best = std::move(r);
      best.best_start = static_cast<int>(i);
    }
  }
  best.starts = reports;
  best.total_iterations = total;
  best.solve_time_s = time;
  return best;
}

namespace {
std::string shell_quoted(const std::string& t) {
  std::string out = "'";
  for (char c : t) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
// stdout of a shell command; nullopt when it could not run or exited non-zero.
std::optional<std::string> command_output(const std::string& cmd) {
  FILE* p = popen((cmd + " 2>/dev/null").c_str(), "r");
  if (!p) return std::nullopt;
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  if (pclose(p) != 0) return std::nullopt;
  return out;
}
}  // namespace

std::string source_commit(const std::string& repo_dir, const std::vector<std::string>& paths) {
  const std::string git = "git -C " + shell_quoted(repo_dir);
  std::optional<std::string> head = command_output(git + " rev-parse --verify HEAD");
  if (!head) return "unknown";
  while (!head->empty() && std::isspace(static_cast<unsigned char>(head->back()))) head->pop_back();
  std::string pathspec;
  for (const auto& p : paths) pathspec += " " + shell_quoted(":/" + p);
  const std::optional<std::string> status = command_output(git + " status --porcelain --untracked-files=normal --" + pathspec);
  if (!status) return "unknown";
  return status->empty() ? *head : *head + "-dirty";
}

namespace {
std::string exact(double x) {
  char buf[32];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}
std::string quoted(const std::string& t) {
  std::string out = "\"";
  for (char c : t) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
std::string pair(const std::array<double, 2>& a) { return "{" + exact(a[0]) + ", " + exact(a[1]) + "}"; }
std::string gains_init(const LandingGains& g) {
  return "{" + pair(g.q_landing_rad) + ", " + pair(g.kp_nm_per_rad) + ", " + pair(g.kd_nm_s_per_rad) + "}";
}
}  // namespace

std::string landing_table_source(const std::vector<LandingTableRow>& rows, const LandingSettings& s,
                                 std::uint64_t leg_config_hash, const std::string& solver, const std::string& commit) {
  std::ostringstream o;
  o << "// Generated by `offline_opt landing-table`: do not edit; regenerate with `make tables`.\n"
    << "// Landing configuration and joint impedance by impact velocity (problem 40), and the\n"
    << "// fixed baseline landing of config/landing.yaml.\n"
    << "#include \"springbok/trajectories/landing_table.hpp\"\n\n"
    << "namespace springbok::trajectories::generated {\n\nnamespace {\nconstexpr LandingEntry kEntries[] = {\n";
  for (const auto& row : rows) {
    const LandingResult& r = row.result;
    o << "    {" << exact(row.impact_velocity_mps) << ", " << gains_init(r.gains) << ", "
      << exact(r.predicted.regen_energy_j) << ", " << exact(r.predicted.impact_loss_j) << ", "
      << pair(r.predicted.impulse_ns) << ", " << exact(s.duration_s) << "},\n";
  }
  char hashes[80];
  std::snprintf(hashes, sizeof hashes, "0x%016" PRIx64 "ull, 0x%016" PRIx64 "ull", leg_config_hash,
                landing_settings_hash(s));
  std::ostringstream settings;
  settings << "tol " << exact(s.tolerance) << ", max_iter " << s.max_iterations << ", " << s.starts.size() << " starts, "
           << s.intervals << " RK4 intervals over " << exact(s.duration_s) << " s";
  o << "};\n}  // namespace\n\n"
    << "extern const LandingTable kLandingTable;\n"
    << "const LandingTable kLandingTable = {\n"
    << "    {" << hashes << ", " << quoted(solver) << ", " << quoted(settings.str()) << ", " << quoted(commit) << "},\n"
    << "    " << rows.size() << ",\n"
    << "    kEntries,\n"
    << "    " << gains_init(s.baseline) << ",\n"
    << "};\n\n}  // namespace springbok::trajectories::generated\n";
  return o.str();
}

}  // namespace springbok::offline_opt
