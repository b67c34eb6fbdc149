#include "springbok/offline_opt/takeoff.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "springbok/model/actuator.hpp"
#include "springbok/model/autodiff.hpp"
#include "springbok/model/battery.hpp"
#include "springbok/offline_opt/leg_bounds.hpp"

namespace springbok::offline_opt {

namespace {
using Vec11 = Eigen::Matrix<double, kTakeoffNx, 1>;
using Vec5 = Eigen::Matrix<double, kTakeoffNu, 1>;
constexpr int kNw = kTakeoffNx + kTakeoffNu + kTakeoffNp;  // w = (x, u, p) of a running stage
using VecW = Eigen::Matrix<double, kNw, 1>;
constexpr double kInf = sqp::kInfinity;

// Solver values to physical values (see kTakeoffScale), for any scalar type.
template <class S, int N>
Eigen::Matrix<S, N, 1> unscaled(const Eigen::Matrix<S, N, 1>& v, int offset) {
  Eigen::Matrix<S, N, 1> out;
  for (int i = 0; i < N; ++i) out[i] = v[i] * S(kTakeoffScale[offset + i]);
  return out;
}
template <int N>
void scale_in_place(Eigen::Ref<Eigen::VectorXd> v, int offset) {
  for (int i = 0; i < N; ++i)
    if (std::abs(v[i]) < 1e19) v[i] /= kTakeoffScale[offset + i];
}

// Ceilings of the take-off problem's values (docs/config.md), far above any jump of this
// leg class: only a typo is refused before the solve it would spoil.
constexpr double kMaxJointSpeedRadPerS = 500.0;  // the leg config's and drive ranges' ceiling
constexpr double kMaxFrictionCoefficient = 2.0;  // the leg config's ceiling
constexpr double kMaxKpNmPerRad = 10000.0;       // the drive ranges' ceilings (firmware.yaml)
constexpr double kMaxKdNmSPerRad = 100.0;
// Each weight is sized to cost well under a millimetre of the ~0.5 m apex; at 1 a
// regularisation outweighs the apex by orders of magnitude (1e308 overflows the cost).
constexpr double kMaxWeight = 1.0;

std::array<double, 2> gains(const model::StrictNode& n, const std::string& key, double max) {
  const auto g = n.numbers<2>(key, model::Bound::kNonNegative);
  if (g[0] > max || g[1] > max) n.fail(key, "expected gains in [0, " + std::to_string(max) + "]");
  return g;
}
}  // namespace

TakeoffSettings read_takeoff_settings(const model::StrictNode& root, const model::Model* leg) {
  TakeoffSettings s;
  const auto grid = root.child("grid");
  s.stance_intervals = grid.integer("stance_intervals", 2, kMaxTakeoffIntervals / 2);
  s.flight_intervals = grid.integer("flight_intervals", 2, kMaxTakeoffIntervals / 2);
  const auto dt = grid.interval("time_step_bounds_s", model::Bound::kPositive, /*strict=*/false);
  s.dt_min_s = dt[0];
  s.dt_max_s = dt[1];
  // The coarse steps: no jump's stance or flight needs a step beyond kMaxTakeoffStepS.
  if (s.dt_max_s > kMaxTakeoffStepS)
    grid.fail("time_step_bounds_s", "expected steps in (0, " + std::to_string(kMaxTakeoffStepS) + "] s, got an upper bound of " +
                                        std::to_string(s.dt_max_s) + " s");
  s.refined_dt_s = grid.number("refined_time_step_s", model::Bound::kPositive);
  // The refined grid re-samples the coarse horizon (at most its intervals at the longest
  // step) at this step: at most kMaxTakeoffIntervals intervals, and no step longer than
  // the coarse grid's longest (a refinement, and a time step below the horizon).
  const double horizon_s = (s.stance_intervals + s.flight_intervals) * s.dt_max_s;
  const double min_refined_s = horizon_s / kMaxTakeoffIntervals;
  if (!(s.refined_dt_s >= min_refined_s && s.refined_dt_s <= s.dt_max_s)) {
    std::ostringstream why;
    why << "expected a step in [" << min_refined_s << ", " << s.dt_max_s << "] s (at most " << kMaxTakeoffIntervals
        << " intervals over the coarse horizon of up to " << horizon_s << " s, and no longer than the longest coarse step), got "
        << s.refined_dt_s << " s";
    grid.fail("refined_time_step_s", why.str());
  }
  const auto lim = root.child("limits");
  s.position_margin_rad = lim.number("position_margin_rad", model::Bound::kNonNegative);
  s.speed_limit_rad_per_s =
      lim.number("speed_limit_rad_per_s", model::Bound::kPositive, kMaxJointSpeedRadPerS, "rad/s");
  s.min_joint_height_m = lim.number("min_joint_height_m", model::Bound::kNonNegative);
  s.apex_min_extension = lim.number_in("apex_min_extension", 0.0, 1.0);
  s.min_normal_force_n = lim.number("min_normal_force_n", model::Bound::kNonNegative);
  s.design_friction_coefficient =
      lim.number("design_friction_coefficient", model::Bound::kPositive, kMaxFrictionCoefficient, "");
  if (leg)
    check_limits_against_leg(lim, *leg, s.position_margin_rad, s.min_joint_height_m, /*knee_bend_sign=*/0,
                             &s.min_normal_force_n);
  s.stance_tip_x_from_hip_m = root.child("stance").number("tip_x_from_hip_m");
  const auto tr = root.child("tracking");
  s.tracking.kp_nm_per_rad = gains(tr, "kp_nm_per_rad", kMaxKpNmPerRad);
  s.tracking.kd_nm_s_per_rad = gains(tr, "kd_nm_s_per_rad", kMaxKdNmSPerRad);
  s.tracking.command_period_s =
      tr.number("command_period_s", model::Bound::kNonNegative, kMaxTakeoffStepS, "s");
  const auto w = root.child("weights");
  s.w_force = w.number("force", model::Bound::kNonNegative, kMaxWeight, "");
  s.w_yank = w.number("yank", model::Bound::kNonNegative, kMaxWeight, "");
  s.w_velocity = w.number("velocity", model::Bound::kNonNegative, kMaxWeight, "");
  s.w_acceleration = w.number("acceleration", model::Bound::kNonNegative, kMaxWeight, "");
  s.w_jerk = w.number("jerk", model::Bound::kNonNegative, kMaxWeight, "");
  const auto guess = root.child("initial_guess");
  s.guess_pose_rad = guess.numbers<2>("pose_rad");
  s.guess_dt_s = guess.number("time_step_s", model::Bound::kPositive, kMaxTakeoffStepS, "s");
  const auto solver = root.child("solver");
  s.tolerance = solver.number("tolerance", model::Bound::kPositive, 1.0, "");
  s.max_iterations = solver.integer("max_iterations", 1, 100000);
  return s;
}

TakeoffSettings load_takeoff_settings(const std::string& path, const model::Model* leg) {
  TakeoffSettings s = model::read_strict(model::StrictDocument::from_file(path),
                                         [&](const model::StrictNode& root) { return read_takeoff_settings(root, leg); });
  s.source = path;
  return s;
}

template <class S>
Eigen::Matrix<S, kNumNodeQuantities, 1> node_quantities(const model::Model& m, double mu,
                                                          const Eigen::Matrix<S, kTakeoffNx, 1>& x,
                                                          const TrackingRipple& ripple) {
  model::DataTpl<S> d;
  const model::Vec3T<S> q = x.template segment<3>(0), v = x.template segment<3>(3), a = x.template segment<3>(6);
  const model::Vec2T<S> f = x.template segment<2>(9);
  const model::Vec3T<S> tau = model::inverse_dynamics<S>(m, q, v, a, f, d);
  Eigen::Matrix<S, kNumNodeQuantities, 1> out;
  out[kGuideForce] = tau[0];
  out[kTorqueHip] = tau[1];
  out[kTorqueKnee] = tau[2];
  out[kCurrentHip] = model::current_for_torque<S>(m, 0, tau[1], v[1], a[1]);
  out[kCurrentKnee] = model::current_for_torque<S>(m, 1, tau[2], v[2], a[2]);
  const model::Vec2T<S> tip_v = d.kin.J_tip * v;
  out[kTipVelX] = tip_v[0];
  out[kTipVelZ] = tip_v[1];
  const model::Vec2T<S> tip_a = d.kin.J_tip * a + d.kin.Jdot_v_tip;
  out[kTipAccX] = tip_a[0];
  out[kTipAccZ] = tip_a[1];
  out[kConePlus] = f[0] - S(mu) * f[1];
  out[kConeMinus] = -f[0] - S(mu) * f[1];
  // The ripple's contact force with the tip held: a joint torque dtau changes the
  // ground force by -(J B^-1 J^T)^-1 J B^-1 dtau (model::forward_dynamics_stance),
  // with the rotor inertia in B as the real drives have it.
  model::Mat3T<S> B = d.B;
  for (int j = 0; j < 2; ++j) B(1 + j, 1 + j) += S(model::rotor_inertia_at_link(m, j));
  const S half_period(ripple.command_period_s / 2);
  const model::Vec3T<S> dtau(S(0.0), (S(ripple.kp_nm_per_rad[0]) * v[1] + S(ripple.kd_nm_s_per_rad[0]) * a[1]) * half_period,
                             (S(ripple.kp_nm_per_rad[1]) * v[2] + S(ripple.kd_nm_s_per_rad[1]) * a[2]) * half_period);
  const Eigen::Matrix<S, 3, 2> Binv_Jt = model::detail::spd_solve3<S, 2>(B, d.kin.J_tip.transpose());
  const model::Vec3T<S> Binv_dtau = model::detail::spd_solve3<S, 1>(B, dtau);
  const model::Mat2T<S> tip_inverse_inertia = d.kin.J_tip * Binv_Jt;
  const model::Vec2T<S> df = -(model::detail::inverse2<S>(tip_inverse_inertia) * (d.kin.J_tip * Binv_dtau));
  const model::Vec2T<S> hi = f + df, lo = f - df;
  out[kRippleConePlusHi] = hi[0] - S(mu) * hi[1];
  out[kRippleConeMinusHi] = -hi[0] - S(mu) * hi[1];
  out[kRippleConePlusLo] = lo[0] - S(mu) * lo[1];
  out[kRippleConeMinusLo] = -lo[0] - S(mu) * lo[1];
  out[kRippleNormalHi] = hi[1];
  out[kRippleNormalLo] = lo[1];
  out[kKneeHeight] = d.kin.knee[1];
  out[kTipHeight] = d.kin.tip[1];
  out[kComVelZ] = (d.kin.J_com * v)[1];
  out[kHipAboveTip] = d.kin.hip[1] - d.kin.tip[1];
  out[kTipXFromHip] = d.kin.tip[0] - d.kin.hip[0];
  return out;
}
template Eigen::Matrix<double, kNumNodeQuantities, 1> node_quantities<double>(const model::Model&, double, const Vec11&,
                                                                               const TrackingRipple&);

TakeoffOcp::TakeoffOcp(const model::Model& model, const TakeoffSettings& settings, int stance_intervals,
                       int flight_intervals, double fixed_dt_s)
    : model_(model), s_(settings), n_stance_(stance_intervals), n_flight_(flight_intervals), fixed_dt_(fixed_dt_s) {
  // The tip is put on the ground at the first node only and then held by its velocity
  // (paper eqs. 12-13): holding both its height and its velocity at every node makes
  // the constraint gradients of neighbouring nodes nearly dependent.
  stance_rows_ = {kGuideForce, kTorqueHip, kTorqueKnee, kCurrentHip, kCurrentKnee, kTipVelX, kTipVelZ, kKneeHeight};
  // The cone for the force plus and minus the tracking ripple implies the cone for the
  // force itself (the cone is convex): with a ripple, those four rows replace its two.
  if (s_.tracking.active())
    stance_rows_.insert(stance_rows_.end(), {kRippleConePlusHi, kRippleConeMinusHi, kRippleConePlusLo,
                                             kRippleConeMinusLo, kRippleNormalHi, kRippleNormalLo});
  else
    stance_rows_.insert(stance_rows_.end(), {kConePlus, kConeMinus});
  first_rows_ = stance_rows_;
  first_rows_.push_back(kTipHeight);
  // With the tip velocity held at every stance node and the jerk held over each
  // interval, the tip acceleration at the nodes obeys a_{k+1} = -a_k (to first order):
  // a free alternating mode that moves the tip by dt^2 a / 6 between the nodes (the
  // 20 ms zig-zag of the coarse optimum, 0.13 mm, which the replay's stuck foot turns
  // into Kp x tracking error of horizontal force). Zero at the first node removes it.
  first_rows_.push_back(kTipAccX);
  first_rows_.push_back(kTipAccZ);
  // The foot placement: on the guide the hip moves vertically only and the tip is still
  // through the stance, so the start pose fixes the tip's x relative to the hip for the
  // whole stance; every stance uses the same one (config/takeoff.yaml).
  first_rows_.push_back(kTipXFromHip);
  flight_rows_ = {kGuideForce, kTorqueHip, kTorqueKnee, kCurrentHip, kCurrentKnee, kKneeHeight, kTipHeight};
  // The lift-off node: no force any more, and the tip still at rest (it was held until
  // this instant). Without this row the last stance interval lets the tip slide and
  // lift by millimetres while the normal force ramps to zero, a motion the stuck foot
  // of the real leg cannot make.
  liftoff_rows_ = flight_rows_;
  liftoff_rows_.push_back(kTipVelX);
  liftoff_rows_.push_back(kTipVelZ);
  final_rows_ = flight_rows_;
  final_rows_.push_back(kComVelZ);
  final_rows_.push_back(kHipAboveTip);
  // Crouched start with the tip on the ground, at rest, the weight on the tip.
  model::Kinematics k;
  forward_kinematics<double>(model_, model::Vec3(0.0, s_.guess_pose_rad[0], s_.guess_pose_rad[1]), model::Vec3::Zero(), k);
  guess_state_.setZero();
  guess_state_ << -k.tip[1], s_.guess_pose_rad[0], s_.guess_pose_rad[1], 0, 0, 0, 0, 0, 0, 0,
      model_.total_mass_kg * model_.gravity_mps2;
}

const std::vector<int>& TakeoffOcp::constrained_quantities(int stage) const {
  if (stage == num_stages()) return final_rows_;
  if (stage == 0) return first_rows_;
  if (stage == n_stance_) return liftoff_rows_;
  return in_stance(stage) ? stance_rows_ : flight_rows_;
}

sqp::StageDimensions TakeoffOcp::dimensions(int stage) const {
  return {kTakeoffNx, stage == num_stages() ? 0 : kTakeoffNu, static_cast<int>(constrained_quantities(stage).size())};
}

void TakeoffOcp::stage_bounds(int stage, sqp::Vec x_lo, sqp::Vec x_hi, sqp::Vec u_lo, sqp::Vec u_hi, sqp::Vec g_lo,
                              sqp::Vec g_hi) const {
  x_lo.setConstant(-kInf);
  x_hi.setConstant(kInf);
  set_configuration_bounds(model_, s_.min_joint_height_m, s_.position_margin_rad, x_lo, x_hi);
  x_lo.segment<2>(4).setConstant(-s_.speed_limit_rad_per_s);
  x_hi.segment<2>(4).setConstant(s_.speed_limit_rad_per_s);
  if (stage == 0) x_lo.segment<3>(3).setZero(), x_hi.segment<3>(3).setZero();  // starts at rest
  if (in_stance(stage)) {
    x_lo[10] = s_.min_normal_force_n;  // unilateral contact, with a margin (config/takeoff.yaml)
  } else {
    x_lo.segment<2>(9).setZero();  // no force in flight
    x_hi.segment<2>(9).setZero();
  }
  scale_in_place<kTakeoffNx>(x_lo, 0);
  scale_in_place<kTakeoffNx>(x_hi, 0);
  u_lo.setConstant(-kInf);
  u_hi.setConstant(kInf);
  const auto& rows = constrained_quantities(stage);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    double lo = -kInf, hi = kInf;
    switch (rows[r]) {
      case kGuideForce: lo = hi = 0.0; break;
      case kTorqueHip: hi = model::torque_limit_nm(model_, 0), lo = -hi; break;
      case kTorqueKnee: hi = model::torque_limit_nm(model_, 1), lo = -hi; break;
      case kCurrentHip: hi = model::current_limit_a(model_, 0), lo = -hi; break;
      case kCurrentKnee: hi = model::current_limit_a(model_, 1), lo = -hi; break;
      case kTipVelX: case kTipVelZ: case kTipAccX: case kTipAccZ: lo = hi = 0.0; break;
      case kConePlus: case kConeMinus: case kRippleConePlusHi: case kRippleConeMinusHi: case kRippleConePlusLo:
      case kRippleConeMinusLo: hi = 0.0; break;
      case kRippleNormalHi: case kRippleNormalLo: lo = s_.min_normal_force_n; break;
      case kKneeHeight: lo = s_.min_joint_height_m; break;
      case kTipHeight:
        lo = 0.0, hi = in_stance(stage) ? 0.0 : kInf;
        if (stage == num_stages() && s_.targets_height()) lo = hi = s_.target_apex_tip_height_m;
        break;
      case kComVelZ: lo = hi = 0.0; break;
      case kHipAboveTip: lo = s_.apex_min_extension * model_.leg_length_m(); break;
      case kTipXFromHip: lo = hi = s_.stance_tip_x_from_hip_m; break;
    }
    g_lo[r] = lo;
    g_hi[r] = hi;
  }
}

void TakeoffOcp::parameter_bounds(sqp::Vec p_lo, sqp::Vec p_hi) const {
  const double dt_scale = kTakeoffScale[kTakeoffNx + kTakeoffNu];
  if (fixed_dt_ > 0) {
    // The stance step is the thrust table's sample period, exactly. The flight step
    // may move by kRefinedFlightStepRange: on a fully fixed grid the flight lasts the
    // re-sampled whole number of steps, and with the apex row (vertical CoM velocity
    // zero at the last node) that fixes a take-off velocity the limits may not reach
    // from the coarse optimum (docs/sqp.md: every QP infeasible on the CI instance).
    p_lo[0] = p_hi[0] = fixed_dt_ / dt_scale;
    p_lo[1] = (1.0 - kRefinedFlightStepRange) * fixed_dt_ / dt_scale;
    p_hi[1] = (1.0 + kRefinedFlightStepRange) * fixed_dt_ / dt_scale;
  } else {
    p_lo.setConstant(s_.dt_min_s / dt_scale);
    p_hi.setConstant(s_.dt_max_s / dt_scale);
  }
}

void TakeoffOcp::initial_guess(int stage, sqp::Vec x, sqp::Vec u) const {
  if (guess_) {
    x = guess_->x[stage];
    if (u.size() > 0) u = guess_->u[stage];
  } else {
    // Crouched and still on the ground, then a ballistic flight of the same rigid
    // pose up to its apex: each phase is dynamically consistent on its own.
    x = guess_state_;
    u.setZero();
    if (!in_stance(stage)) {
      const double t = (stage - n_stance_) * s_.guess_dt_s;
      const double v0 = model_.gravity_mps2 * n_flight_ * s_.guess_dt_s;  // apex at the last node
      x[0] += v0 * t - 0.5 * model_.gravity_mps2 * t * t;
      x[3] = v0 - model_.gravity_mps2 * t;
      x[6] = -model_.gravity_mps2;
      x.segment<2>(9).setZero();
    }
  }
  scale_in_place<kTakeoffNx>(x, 0);
  if (u.size() > 0) scale_in_place<kTakeoffNu>(u, kTakeoffNx);
}

void TakeoffOcp::initial_parameters(sqp::Vec p) const {
  if (fixed_dt_ > 0)  // the stance step fixed; the flight step the guess's, within its range
    p << fixed_dt_, std::clamp(guess_ ? guess_->dt_flight_s : fixed_dt_, (1 - kRefinedFlightStepRange) * fixed_dt_,
                               (1 + kRefinedFlightStepRange) * fixed_dt_);
  else if (guess_)
    p << guess_->dt_stance_s, guess_->dt_flight_s;
  else
    p.setConstant(s_.guess_dt_s);
  scale_in_place<kTakeoffNp>(p, kTakeoffNx + kTakeoffNu);
}

namespace {

// Time-integrated quadratic regularisation of one running stage, w = (x, u, p), and
// for the family of jumps the battery energy drawn over the interval (net: what the
// drives regenerate in the counter-movement goes back into the pack; the inductive
// term is dropped, as in the paper).
template <class S>
S running_cost(const model::Model& m, const TakeoffSettings& s, bool stance, const Eigen::Matrix<S, kNw, 1>& w) {
  const S dt = stance ? w[kTakeoffNx + kTakeoffNu] : w[kTakeoffNx + kTakeoffNu + 1];
  S sum = S(s.w_force) * w.template segment<2>(9).squaredNorm() +
          S(s.w_yank) * w.template segment<2>(kTakeoffNx + 3).squaredNorm() +
          S(s.w_velocity) * w.template segment<3>(3).squaredNorm() +
          S(s.w_acceleration) * w.template segment<3>(6).squaredNorm() +
          S(s.w_jerk) * w.template segment<3>(kTakeoffNx).squaredNorm();
  if (s.targets_height()) {
    const Eigen::Matrix<S, kTakeoffNx, 1> x = w.template head<kTakeoffNx>();
    const auto nq = node_quantities<S>(m, m.config.friction_coefficient, x);
    for (int j = 0; j < 2; ++j)
      sum -= model::battery_power_w<S>(m.config.actuators[j], nq[kCurrentHip + j], S(0.0), x[4 + j]) /
             S(kTakeoffEnergyScaleJ);
  }
  return dt * sum;
}

// [running cost; next state] of a running stage.
// Takes solver (scaled) values; the next state comes back scaled too.
template <class S>
Eigen::Matrix<S, 1 + kTakeoffNx, 1> cost_and_transition(const model::Model& m, const TakeoffSettings& s, bool stance,
                                                       const Eigen::Matrix<S, kNw, 1>& w_scaled) {
  const Eigen::Matrix<S, kNw, 1> w = unscaled<S, kNw>(w_scaled, 0);
  Eigen::Matrix<S, 1 + kTakeoffNx, 1> y;
  y[0] = running_cost<S>(m, s, stance, w);
  const S dt = stance ? w[kTakeoffNx + kTakeoffNu] : w[kTakeoffNx + kTakeoffNu + 1];
  const Eigen::Matrix<S, kTakeoffNx, 1> x = w.template head<kTakeoffNx>();
  const Eigen::Matrix<S, kTakeoffNu, 1> u = w.template segment<kTakeoffNu>(kTakeoffNx);
  const Eigen::Matrix<S, kTakeoffNx, 1> next = integrate_interval<S>(x, u, dt);
  for (int i = 0; i < kTakeoffNx; ++i) y[1 + i] = next[i] / S(kTakeoffScale[i]);
  return y;
}

// Terminal cost: the apex tip height, maximised (none for the family: the height is a
// constraint there).
template <class S>
Eigen::Matrix<S, 1, 1> terminal_cost(const model::Model& m, const TakeoffSettings& s,
                                     const Eigen::Matrix<S, kTakeoffNx, 1>& x) {  // q is unscaled
  model::KinematicsTpl<S> k;
  const model::Vec3T<S> q = x.template head<3>(), v = model::Vec3T<S>::Zero();
  model::forward_kinematics<S>(m, q, v, k);
  const S tip = k.tip[1];
  return Eigen::Matrix<S, 1, 1>(s.targets_height() ? S(S(0.0) * tip) : S(-tip));
}

// Node quantities of a scaled node state.
template <class S>
Eigen::Matrix<S, kNumNodeQuantities, 1> scaled_node_quantities(const model::Model& m, double mu, const TrackingRipple& ripple,
                                                                 const Eigen::Matrix<S, kTakeoffNx, 1>& x_scaled) {
  return node_quantities<S>(m, mu, unscaled<S, kTakeoffNx>(x_scaled, 0), ripple);
}

VecW stack(sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec p) {
  VecW w;
  w << x, u, p;
  return w;
}

}  // namespace

bool TakeoffOcp::evaluate(int stage, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec p, double& cost,
                          sqp::Vec next_state, sqp::Vec path) {
  const Vec11 xs = x;
  const auto nq = scaled_node_quantities<double>(model_, s_.design_friction_coefficient, s_.tracking, xs);
  const auto& rows = constrained_quantities(stage);
  for (std::size_t r = 0; r < rows.size(); ++r) path[r] = nq[rows[r]];
  if (stage == num_stages()) {
    cost = terminal_cost<double>(model_, s_, xs)[0];
  } else {
    const auto y = cost_and_transition<double>(model_, s_, in_stance(stage), stack(x, u, p));
    cost = y[0];
    next_state = y.tail<kTakeoffNx>();
  }
  return nq.allFinite() && std::isfinite(cost);
}

bool TakeoffOcp::evaluate_derivatives(int stage, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec p,
                                      sqp::Vec cost_gradient, sqp::Mat dynamics_jacobian, sqp::Mat path_jacobian) {
  const Vec11 xs = x;
  const double mu = s_.design_friction_coefficient;
  Eigen::Matrix<double, kNumNodeQuantities, 1> nq;
  Eigen::Matrix<double, kNumNodeQuantities, kTakeoffNx> dnq;
  model::ad::jacobian<kNumNodeQuantities, kTakeoffNx>([&](const auto& xx) { return scaled_node_quantities(model_, mu, s_.tracking, xx); }, xs,
                                                     nq, dnq);
  const auto& rows = constrained_quantities(stage);
  path_jacobian.setZero();
  for (std::size_t r = 0; r < rows.size(); ++r) path_jacobian.row(r).head<kTakeoffNx>() = dnq.row(rows[r]);
  if (stage == num_stages()) {
    Eigen::Matrix<double, 1, 1> c;
    Eigen::Matrix<double, 1, kTakeoffNx> dc;
    model::ad::jacobian<1, kTakeoffNx>([&](const auto& xx) { return terminal_cost(model_, s_, xx); }, xs, c, dc);
    cost_gradient.setZero();
    cost_gradient.head<kTakeoffNx>() = dc.transpose();
    return dnq.allFinite();
  }
  Eigen::Matrix<double, 1 + kTakeoffNx, 1> y;
  Eigen::Matrix<double, 1 + kTakeoffNx, kNw> dy;
  const bool stance = in_stance(stage);
  model::ad::jacobian<1 + kTakeoffNx, kNw>([&](const auto& w) { return cost_and_transition(model_, s_, stance, w); },
                                           stack(x, u, p), y, dy);
  cost_gradient = dy.row(0).transpose();
  dynamics_jacobian = dy.bottomRows<kTakeoffNx>();
  return dnq.allFinite() && dy.allFinite();
}

bool TakeoffOcp::evaluate_hessian(int stage, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec p, double cost_weight,
                                  sqp::ConstVec dynamics_weights, sqp::ConstVec path_weights, sqp::Mat hessian) {
  // The second-order pass yields the first derivatives too: one implementation of both.
  const sqp::StageDimensions d = dimensions(stage);
  const int nw = d.states + d.controls + kTakeoffNp;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kNw, 1> cost_gradient(nw);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kTakeoffNx, kNw> dynamics_jacobian(stage < num_stages() ? kTakeoffNx : 0, nw);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kNumNodeQuantities, kNw> path_jacobian(d.path_constraints, nw);
  return evaluate_derivatives_and_hessian(stage, x, u, p, cost_weight, dynamics_weights, path_weights, cost_gradient,
                                          dynamics_jacobian, path_jacobian, hessian);
}

bool TakeoffOcp::evaluate_derivatives_and_hessian(int stage, sqp::ConstVec x, sqp::ConstVec u, sqp::ConstVec p,
                                                  double cost_weight, sqp::ConstVec dynamics_weights,
                                                  sqp::ConstVec path_weights, sqp::Vec cost_gradient,
                                                  sqp::Mat dynamics_jacobian, sqp::Mat path_jacobian, sqp::Mat hessian) {
  const Vec11 xs = x;
  const double mu = s_.design_friction_coefficient;
  Eigen::Matrix<double, kNumNodeQuantities, 1> weights = Eigen::Matrix<double, kNumNodeQuantities, 1>::Zero();
  const auto& rows = constrained_quantities(stage);
  for (std::size_t r = 0; r < rows.size(); ++r) weights[rows[r]] = path_weights[r];
  Eigen::Matrix<double, kNumNodeQuantities, 1> nq;
  Eigen::Matrix<double, kNumNodeQuantities, kTakeoffNx> dnq;
  Eigen::Matrix<double, kTakeoffNx, kTakeoffNx> h_nq;
  model::ad::jacobian_and_weighted_hessian<kNumNodeQuantities, kTakeoffNx>(
      [&](const auto& xx) { return scaled_node_quantities(model_, mu, s_.tracking, xx); }, xs, weights, nq, dnq, h_nq);
  path_jacobian.setZero();
  for (std::size_t r = 0; r < rows.size(); ++r) path_jacobian.row(r).head<kTakeoffNx>() = dnq.row(rows[r]);
  hessian.setZero();
  hessian.topLeftCorner<kTakeoffNx, kTakeoffNx>() = h_nq;
  if (stage == num_stages()) {
    Eigen::Matrix<double, 1, 1> c;
    Eigen::Matrix<double, 1, kTakeoffNx> dc;
    Eigen::Matrix<double, kTakeoffNx, kTakeoffNx> h_c;
    model::ad::jacobian_and_weighted_hessian<1, kTakeoffNx>([&](const auto& xx) { return terminal_cost(model_, s_, xx); }, xs,
                                                            Eigen::Matrix<double, 1, 1>(cost_weight), c, dc, h_c);
    cost_gradient.setZero();
    cost_gradient.head<kTakeoffNx>() = dc.transpose();
    hessian.topLeftCorner<kTakeoffNx, kTakeoffNx>() += h_c;
    return dnq.allFinite() && hessian.allFinite();
  }
  Eigen::Matrix<double, 1 + kTakeoffNx, 1> w_dyn;
  w_dyn << cost_weight, dynamics_weights;
  const bool stance = in_stance(stage);
  Eigen::Matrix<double, 1 + kTakeoffNx, 1> y;
  Eigen::Matrix<double, 1 + kTakeoffNx, kNw> dy;
  Eigen::Matrix<double, kNw, kNw> h_y;
  model::ad::jacobian_and_weighted_hessian<1 + kTakeoffNx, kNw>(
      [&](const auto& w) { return cost_and_transition(model_, s_, stance, w); }, stack(x, u, p), w_dyn, y, dy, h_y);
  cost_gradient = dy.row(0).transpose();
  dynamics_jacobian = dy.bottomRows<kTakeoffNx>();
  hessian += h_y;
  return dnq.allFinite() && dy.allFinite() && hessian.allFinite();
}

TakeoffTrajectory TakeoffOcp::unpack(const Eigen::VectorXd& z) const {
  const sqp::OcpLayout layout(*this);
  TakeoffTrajectory t;
  t.stance_intervals = n_stance_;
  const double dt_scale = kTakeoffScale[kTakeoffNx + kTakeoffNu];
  t.dt_stance_s = z[layout.p_offset] * dt_scale;
  t.dt_flight_s = z[layout.p_offset + 1] * dt_scale;
  for (int k = 0; k <= num_stages(); ++k) {
    const auto& st = layout.stages[k];
    t.x.push_back(unscaled<double, kTakeoffNx>(z.segment<kTakeoffNx>(st.x_offset), 0));
    t.u.push_back(st.nu > 0 ? unscaled<double, kTakeoffNu>(z.segment<kTakeoffNu>(st.x_offset + kTakeoffNx), kTakeoffNx)
                            : Vec5::Zero());
  }
  return t;
}

Eigen::VectorXd TakeoffOcp::pack(const TakeoffTrajectory& t) const {
  const sqp::OcpLayout layout(*this);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(layout.num_variables);
  const double dt_scale = kTakeoffScale[kTakeoffNx + kTakeoffNu];
  z[layout.p_offset] = t.dt_stance_s / dt_scale;
  z[layout.p_offset + 1] = t.dt_flight_s / dt_scale;
  for (int k = 0; k <= num_stages(); ++k) {
    const auto& st = layout.stages[k];
    for (int i = 0; i < kTakeoffNx; ++i) z[st.x_offset + i] = t.x[k][i] / kTakeoffScale[i];
    for (int i = 0; i < st.nu; ++i) z[st.x_offset + kTakeoffNx + i] = t.u[k][i] / kTakeoffScale[kTakeoffNx + i];
  }
  return z;
}

double TakeoffTrajectory::time_of(int node) const {
  const int ns = std::min(node, stance_intervals);
  return ns * dt_stance_s + std::max(0, node - stance_intervals) * dt_flight_s;
}

Eigen::Matrix<double, kTakeoffNx, 1> TakeoffTrajectory::state_at(double t) const {
  int k = 0;
  while (k < intervals() - 1 && time_of(k + 1) <= t) ++k;
  return integrate_interval<double>(x[k], u[k], std::clamp(t - time_of(k), 0.0, step_of(k)));
}

void make_stance_force_consistent(const model::Model& m, TakeoffTrajectory& t) {
  for (int k = 0; k < t.stance_intervals; ++k) {
    auto& x = t.x[k];
    Vec11 no_vertical_force = x;
    no_vertical_force[10] = 0.0;
    // The guide row is linear in f_z with coefficient -1 (the tip's height moves one
    // to one with the base): this f_z makes it zero.
    x[10] = node_quantities<double>(m, m.config.friction_coefficient, no_vertical_force)[kGuideForce];
  }
  for (int k = 0; k < t.intervals(); ++k) t.u[k][4] = (t.x[k + 1][10] - t.x[k][10]) / t.step_of(k);
}

TakeoffTrajectory TakeoffTrajectory::resampled(double dt) const {
  const double t_stance = stance_intervals * dt_stance_s;
  const double t_flight = (intervals() - stance_intervals) * dt_flight_s;
  const int ns = std::max(2, static_cast<int>(std::lround(t_stance / dt)));
  const int nf = std::max(2, static_cast<int>(std::lround(t_flight / dt)));
  TakeoffTrajectory r;
  r.stance_intervals = ns;
  // The stance on the grid of step dt, sampled at its own (slightly stretched) times so
  // that lift-off falls on a node: the refined solve repairs the small defects this
  // makes. The flight keeps its duration: its step is a free parameter of the refined
  // problem (kRefinedFlightStepRange), so it is sampled at exactly that step and its
  // defects stay those of the exact trajectory.
  r.dt_stance_s = dt;
  r.dt_flight_s = t_flight / nf;
  for (int i = 0; i <= ns + nf; ++i) {
    const double t = i <= ns ? t_stance * i / ns : t_stance + t_flight * (i - ns) / nf;
    r.x.push_back(state_at(t));
  }
  for (int i = 0; i < ns + nf; ++i) {
    const double h = r.step_of(i);
    Eigen::Matrix<double, kTakeoffNu, 1> u;
    u << (r.x[i + 1].segment<3>(6) - r.x[i].segment<3>(6)) / h, (r.x[i + 1].segment<2>(9) - r.x[i].segment<2>(9)) / h;
    r.u.push_back(u);
  }
  r.u.push_back(Eigen::Matrix<double, kTakeoffNu, 1>::Zero());
  for (int i = ns; i <= ns + nf; ++i) r.x[i].segment<2>(9).setZero();  // flight: exactly no force
  return r;
}

}  // namespace springbok::offline_opt
