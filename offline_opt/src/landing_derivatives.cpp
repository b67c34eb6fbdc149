#include "landing_derivatives.hpp"

#include <array>

#include "springbok/model/actuator.hpp"
#include "springbok/model/autodiff.hpp"
#include "springbok/model/battery.hpp"
#include "springbok/model/fast_derivatives.hpp"

namespace springbok::offline_opt {

namespace {
constexpr int kNw = kLandingNw, kNx = kLandingNx, kNq = kNumLandingQuantities;
using VecW = Eigen::Matrix<double, kNw, 1>;
using RowW = Eigen::Matrix<double, 1, kNw>;
using MatW = Eigen::Matrix<double, kNw, kNw>;
using VecX = Eigen::Matrix<double, kNx, 1>;
using MatXW = Eigen::Matrix<double, kNx, kNw>;
// Physical w = [q (0..2), v (3..5), q_landing (6, 7), Kp (8, 9), Kd (10, 11)].
constexpr int kV = 3, kQl = 6, kKp = 8, kKd = 10;

void add_symmetric(MatW& H, int i, int j, double value) {
  H(i, j) += value;
  if (i != j) H(j, i) += value;
}

// landing.cpp's closed loop per joint: tau_cmd = Kp (q_l - q) - Kd v, i_q = c tau_cmd
// (current_for_torque at rest), generalised torque g i_q - friction(v)
// (torque_for_current). c and g are the model's own linear factors, the friction's
// derivatives a one-input second-order dual of model::friction_torque. `at_rest`: the
// velocity set to zero (not a variable).
struct ClosedLoop {
  model::Vec3 tau = model::Vec3::Zero();
  Eigen::Matrix<double, 3, kNw> tau_w = Eigen::Matrix<double, 3, kNw>::Zero();
  model::Vec2 iq = model::Vec2::Zero();
  Eigen::Matrix<double, 2, kNw> iq_w = Eigen::Matrix<double, 2, kNw>::Zero();
  double c[2] = {0, 0}, g[2] = {0, 0}, friction_vv[2] = {0, 0};
  bool at_rest = false;

  void compute(const model::Model& m, const VecW& w, bool rest) {
    at_rest = rest;
    for (int j = 0; j < 2; ++j) {
      c[j] = model::current_for_torque<double>(m, j, 1.0, 0.0, 0.0);
      g[j] = model::torque_for_current<double>(m, j, 1.0, 0.0, 0.0);
      const double q = w[1 + j], v = rest ? 0.0 : w[kV + 1 + j], ql = w[kQl + j], kp = w[kKp + j], kd = w[kKd + j];
      const double tau_cmd = kp * (ql - q) - kd * v;
      iq[j] = model::current_for_torque<double>(m, j, tau_cmd, 0.0, 0.0);
      tau[1 + j] = model::torque_for_current<double>(m, j, iq[j], v, 0.0);
      auto row = iq_w.row(j);
      row.setZero();
      row[1 + j] = -c[j] * kp;
      row[kQl + j] = c[j] * kp;
      row[kKp + j] = c[j] * (ql - q);
      if (!rest) row[kV + 1 + j] = -c[j] * kd, row[kKd + j] = -c[j] * v;
      tau_w.row(1 + j) = g[j] * row;
      friction_vv[j] = 0.0;
      if (!rest) {
        const auto f = model::friction_torque(m.config.actuators[j], model::ad::Dual2<1>::variable(v, 0));
        tau_w(1 + j, kV + 1 + j) -= f.active ? f.G[0] : 0.0;
        friction_vv[j] = f.active ? f.H[0] : 0.0;
      }
    }
  }
  // H += sum_j rho_j i_q,j'' (bilinear in the gains and the pose / speed).
  void add_current_hessian(const model::Vec2& rho, MatW& H) const {
    for (int j = 0; j < 2; ++j) {
      const double e = rho[j] * c[j];
      add_symmetric(H, kKp + j, kQl + j, e);
      add_symmetric(H, kKp + j, 1 + j, -e);
      if (!at_rest) add_symmetric(H, kKd + j, kV + 1 + j, -e);
    }
  }
  // H += sum_j omega_j tau_{1+j}''.
  void add_torque_hessian(const model::Vec2& omega, MatW& H) const {
    add_current_hessian(model::Vec2(omega[0] * g[0], omega[1] * g[1]), H);
    if (!at_rest)
      for (int j = 0; j < 2; ++j) H(kV + 1 + j, kV + 1 + j) -= omega[j] * friction_vv[j];
  }
};

// Stance dynamics at physical w through the closed loop: x = [q, v, tau(w)].
struct StanceAt {
  ClosedLoop loop;
  model::ForwardDynamicsPoint dynamics;
  Eigen::Matrix<double, 5, kNw> jacobian;  // d [a, f] / dw

  void compute(const model::Model& m, const model::LegTermsParameters& p, const VecW& w, bool rest,
               bool second_order) {
    loop.compute(m, w, rest);
    const model::Vec3 q = w.segment<3>(0), v = rest ? model::Vec3::Zero() : model::Vec3(w.segment<3>(kV));
    dynamics.compute(m, p, model::ContactMode::kStance, q, v, loop.tau, second_order);
    jacobian.setZero();
    jacobian.leftCols<3>() = dynamics.jacobian.leftCols<3>();
    if (!rest) jacobian.middleCols<3>(kV) = dynamics.jacobian.middleCols<3>(3);
    jacobian += dynamics.jacobian.rightCols<3>() * loop.tau_w;
  }
  // Hessian over w of w_a . a + w_f . f.
  MatW weighted_hessian(const model::Vec3& w_a, const model::Vec2& w_f) const {
    const model::Mat9 H9 = dynamics.weighted_hessian(w_a, w_f);
    Eigen::Matrix<double, 9, kNw> T = Eigen::Matrix<double, 9, kNw>::Zero();
    T.block<3, 3>(0, 0).setIdentity();
    if (!loop.at_rest) T.block<3, 3>(3, kV).setIdentity();
    T.bottomRows<3>() = loop.tau_w;
    MatW H = T.transpose() * H9 * T;
    const Eigen::Matrix<double, 1, 9> weighted =
        w_a.transpose() * dynamics.jacobian.topRows<3>() + w_f.transpose() * dynamics.jacobian.bottomRows<2>();
    loop.add_torque_hessian(model::Vec2(weighted[7], weighted[8]), H);
    return H;
  }
};

// H's (q_hip, q_knee) block += weight x the second derivatives of a position term.
void add_pose_hessian(const model::Term2& t, double weight, MatW& H) {
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) H(1 + a, 1 + b) += weight * t.second(a, b);
}
RowW pose_gradient(const model::Term2& t, bool with_z_base) {
  RowW r = RowW::Zero();
  r[0] = with_z_base ? 1.0 : 0.0;
  r[1] = t.d[0];
  r[2] = t.d[1];
  return r;
}

// RK4 (landing_rk4_step) over w: the scaled next state's Jacobian; with weights, the
// Hessian of omega . next (physical) by the second-order adjoint.
void rk4_derivatives(const model::Model& m, const model::LegTermsParameters& p, const VecW& w, double h,
                     const VecX* omega, MatXW& jacobian, MatW& H) {
  std::array<StanceAt, 4> rate;
  std::array<VecX, 4> k;
  std::array<MatXW, 4> dk, F_y;
  std::array<MatW, 4> D;
  const double step[4] = {0.0, h / 2.0, h / 2.0, h};
  const VecX x = w.head<kNx>();
  for (int i = 0; i < 4; ++i) {
    VecW y = w;
    D[i].setIdentity();
    if (i > 0) {
      y.head<kNx>() = x + step[i] * k[i - 1];
      D[i].topRows<kNx>() += step[i] * dk[i - 1];
    }
    rate[i].compute(m, p, y, false, true);
    k[i] << y.segment<3>(kV), rate[i].dynamics.a;
    F_y[i].setZero();
    F_y[i].block<3, 3>(0, kV).setIdentity();
    F_y[i].bottomRows<3>() = rate[i].jacobian.topRows<3>();
    dk[i] = F_y[i] * D[i];
  }
  jacobian = (h / 6.0) * (dk[0] + 2.0 * dk[1] + 2.0 * dk[2] + dk[3]);
  jacobian.leftCols<kNx>() += Eigen::Matrix<double, kNx, kNx>::Identity();
  if (!omega) return;
  // kappa_i: the adjoint of rate i, through the later stages y_{i+1} = x + step k_i.
  std::array<VecX, 4> kappa;
  const double weight[4] = {h / 6.0, h / 3.0, h / 3.0, h / 6.0};
  kappa[3] = weight[3] * *omega;
  for (int i = 2; i >= 0; --i) kappa[i] = weight[i] * *omega + step[i + 1] * (F_y[i + 1].transpose() * kappa[i + 1]).head<kNx>();
  for (int i = 0; i < 4; ++i) {
    const MatW Hi = rate[i].weighted_hessian(kappa[i].tail<3>(), model::Vec2::Zero());
    H += D[i].transpose() * Hi * D[i];
  }
}
}  // namespace

void landing_stage_derivatives(const model::Model& m, const model::LegTermsParameters& p, const LandingSettings& s,
                               double V, int stage, const VecW& w_scaled, double cost_weight,
                               const VecX& dynamics_weights, const Eigen::Matrix<double, kNq, 1>& quantity_weights,
                               bool with_hessian, LandingStageDerivatives& out) {
  VecW w;
  for (int i = 0; i < kNw; ++i) w[i] = w_scaled[i] * kLandingScale[i];
  const int N = s.intervals;
  const double mu = s.design_friction_coefficient;
  const double cw = cost_weight / kLandingCostScale;  // per joule of the stage cost
  Eigen::Matrix<double, kNq, 1> pi = quantity_weights;
  const double trapezoid = (stage == 0 || stage == N) ? 0.5 : 1.0;
  auto& Q = out.quantity_jacobian;
  Q.setZero();
  MatW H = MatW::Zero();
  RowW cost = RowW::Zero();  // d (stage cost, J) / dw

  StanceAt node;
  node.compute(m, p, w, false, true);
  const model::LegTerms& t = node.dynamics.terms();
  const RowW fx = node.jacobian.row(3), fz = node.jacobian.row(4);
  Q.row(kLqForceZ) = fz;
  Q.row(kLqConePlus) = fx - mu * fz;
  Q.row(kLqConeMinus) = -fx - mu * fz;
  Q.row(kLqCurrentHip) = node.loop.iq_w.row(0);
  Q.row(kLqCurrentKnee) = node.loop.iq_w.row(1);
  Q.row(kLqKneeHeight) = pose_gradient(t.knee_rel[1], true);
  Q.row(kLqTipHeight) = pose_gradient(t.tip_rel[1], true);
  Q.row(kLqTipX) = pose_gradient(t.tip_rel[0], false);
  Q(kLqLandingHip, 1) = Q(kLqLandingKnee, 2) = 1.0;
  Q(kLqLandingHip, kQl) = Q(kLqLandingKnee, kQl + 1) = -1.0;
  // Battery power: sum over the joints of model::battery_power_w(i_q, 0, v), each by a
  // two-input second-order dual; the regenerated power its smooth positive part.
  std::array<model::ad::Dual2<2>, 2> joint_power;
  std::array<Eigen::Matrix<double, 2, kNw>, 2> power_args;
  double power = 0.0;
  RowW power_w = RowW::Zero();
  for (int j = 0; j < 2; ++j) {
    using D2 = model::ad::Dual2<2>;
    joint_power[j] = model::battery_power_w<D2>(m.config.actuators[j], D2::variable(node.loop.iq[j], 0), D2(0.0),
                                                D2::variable(w[kV + 1 + j], 1));
    power += joint_power[j].v;
    power_args[j].setZero();
    power_args[j].row(0) = node.loop.iq_w.row(j);
    power_args[j](1, kV + 1 + j) = 1.0;
    power_w += joint_power[j].G[0] * power_args[j].row(0) + joint_power[j].G[1] * power_args[j].row(1);
  }
  const auto regen = smooth_positive_part(model::ad::Dual2<1>::variable(power, 0), s.positive_part_smoothing_w);
  Q.row(kLqBatteryPower) = power_w;
  Q.row(kLqRegenPower) = regen.G[0] * power_w;
  cost += -trapezoid * s.dt() * Q.row(kLqRegenPower);
  const double regen_weight = pi[kLqRegenPower] - cw * trapezoid * s.dt();

  if (stage == 0) {  // the impact: a function of the pose alone, by a two-input dual
    using D2 = model::ad::Dual2<2>;
    model::DataTpl<D2> d;
    const model::Vec3T<D2> q(D2(w[0]), D2::variable(w[1], 0), D2::variable(w[2], 1));
    model::compute_dynamics_terms<D2>(m, q, model::Vec3T<D2>::Zero(), d);
    model::Vec3T<D2> v_plus;
    model::Vec2T<D2> impulse;
    D2 loss;
    sticking_impact<D2>(d, V, v_plus, impulse, loss);
    std::array<std::pair<int, D2>, 6> rows{{{kLqImpactVz, -v_plus[0]},
                                             {kLqImpactVhip, -v_plus[1]},
                                             {kLqImpactVknee, -v_plus[2]},
                                             {kLqImpulseConePlus, impulse[0] - mu * impulse[1]},
                                             {kLqImpulseConeMinus, -impulse[0] - mu * impulse[1]},
                                             {kLqImpactLoss, loss}}};
    const double loss_weight = pi[kLqImpactLoss] + cw * s.w_impact_loss;
    for (auto& [row, value] : rows) {
      if (!value.active) continue;
      Q(row, 1) = value.G[0];
      Q(row, 2) = value.G[1];
      if (with_hessian) {
        const double weight = row == kLqImpactLoss ? loss_weight : pi[row];
        for (int a = 0; a < 2; ++a)
          for (int b = 0; b < 2; ++b) H(1 + a, 1 + b) += weight * value.H[a * 2 + b];
      }
    }
    for (int j = 0; j < 3; ++j) Q(kLqImpactVz + j, kV + j) += 1.0;
    cost += s.w_impact_loss * Q.row(kLqImpactLoss);
    for (int j = 0; j < 2; ++j) {
      cost[kKp + j] += 2.0 * s.w_kp * w[kKp + j];
      cost[kKd + j] += 2.0 * s.w_kd * w[kKd + j];
      H(kKp + j, kKp + j) += cw * 2.0 * s.w_kp;
      H(kKd + j, kKd + j) += cw * 2.0 * s.w_kd;
    }
  }
  StanceAt rest;
  if (stage == N) {  // the knee's acceleration at rest in the node's pose; the terminal speed
    rest.compute(m, p, w, true, true);
    Q.row(kLqRestAccelKnee) = rest.jacobian.row(2);
    for (int j = 0; j < 3; ++j) {
      cost[kV + j] += 2.0 * s.w_terminal_velocity * w[kV + j];
      H(kV + j, kV + j) += cw * 2.0 * s.w_terminal_velocity;
    }
  }

  if (with_hessian) {
    const model::Vec2 w_f(pi[kLqConePlus] - pi[kLqConeMinus],
                          pi[kLqForceZ] - mu * (pi[kLqConePlus] + pi[kLqConeMinus]));
    H += node.weighted_hessian(model::Vec3::Zero(), w_f);
    node.loop.add_current_hessian(model::Vec2(pi[kLqCurrentHip], pi[kLqCurrentKnee]), H);
    add_pose_hessian(t.knee_rel[1], pi[kLqKneeHeight], H);
    add_pose_hessian(t.tip_rel[1], pi[kLqTipHeight], H);
    add_pose_hessian(t.tip_rel[0], pi[kLqTipX], H);
    // Power: P'' = sum_j A_j' P_j'' A_j + P_j,iq i_q,j''; regen R(P): R' P'' + R'' P' P''.
    const double power_weight = pi[kLqBatteryPower] + regen_weight * regen.G[0];
    for (int j = 0; j < 2; ++j) {
      Eigen::Matrix2d Pj;
      Pj << joint_power[j].H[0], joint_power[j].H[1], joint_power[j].H[2], joint_power[j].H[3];
      H += power_weight * power_args[j].transpose() * Pj * power_args[j];
    }
    node.loop.add_current_hessian(power_weight * model::Vec2(joint_power[0].G[0], joint_power[1].G[0]), H);
    H += (regen_weight * regen.H[0]) * power_w.transpose() * power_w;
    if (stage == N) H += rest.weighted_hessian(model::Vec3(0.0, 0.0, pi[kLqRestAccelKnee]), model::Vec2::Zero());
  }

  MatXW next = MatXW::Zero();
  if (stage < N) {
    VecX omega;
    for (int i = 0; i < kNx; ++i) omega[i] = dynamics_weights[i] / kLandingScale[i];
    rk4_derivatives(m, p, w, s.dt(), with_hessian ? &omega : nullptr, next, H);
  }

  // Back to the solver's scaled variables and units.
  for (int j = 0; j < kNw; ++j) {
    const double sj = kLandingScale[j];
    out.cost_gradient[j] = cost[j] / kLandingCostScale * sj;
    Q.col(j) *= sj;
    for (int i = 0; i < kNx; ++i) out.dynamics_jacobian(i, j) = next(i, j) * sj / kLandingScale[i];
    if (with_hessian)
      for (int i = 0; i < kNw; ++i) out.hessian(i, j) = H(i, j) * kLandingScale[i] * sj;
  }
}

}  // namespace springbok::offline_opt
