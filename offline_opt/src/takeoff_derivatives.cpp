#include "takeoff_derivatives.hpp"

#include "springbok/model/actuator.hpp"
#include "springbok/model/autodiff.hpp"
#include "springbok/model/battery.hpp"
#include "springbok/model/fast_derivatives.hpp"

namespace springbok::offline_opt {

namespace {
constexpr int kNx = kTakeoffNx, kNw = kTakeoffNw, kNq = kNumNodeQuantities;
using VecX = Eigen::Matrix<double, kNx, 1>;
using RowX = Eigen::Matrix<double, 1, kNx>;
using MatX = Eigen::Matrix<double, kNx, kNx>;
using VecW = Eigen::Matrix<double, kNw, 1>;
using MatW = Eigen::Matrix<double, kNw, kNw>;
// Physical x = [q (0..2), v (3..5), a (6..8), f (9, 10)]; w = [x, jerk (11..13), yank (14, 15),
// dt_stance (16), dt_flight (17)]. z = (q_hip, q_knee, v_hip, v_knee) of the terms.
constexpr int kV = 3, kA = 6, kF = 9, kJerk = 11, kYank = 14, kDt = 16;
constexpr int kZ[4] = {1, 2, kV + 1, kV + 2};

// The node quantities' Jacobian over x and the Hessian of their weighted sum.
class NodeQuantities {
 public:
  NodeQuantities(const model::Model& m, const model::LegTermsParameters& p, double mu, const TrackingRipple& ripple,
                 const VecX& x)
      : m_(m), mu_(mu), x_(x) {
    model::leg_terms(m, p, x.segment<3>(0), x.segment<3>(kV), t_);
    jacobian_.setZero();
    for (int i = 0; i < 3; ++i) jacobian_.row(kGuideForce + i) = torque_gradient(i);
    for (int j = 0; j < 2; ++j) {
      c_[j] = model::current_for_torque<double>(m, j, 1.0, 0.0, 0.0);
      c_a_[j] = model::current_for_torque<double>(m, j, 0.0, 0.0, 1.0);
      const auto fr = model::friction_torque(m.config.actuators[j], model::ad::Dual2<1>::variable(x[kV + 1 + j], 0));
      friction_v_[j] = fr.active ? fr.G[0] : 0.0;
      friction_vv_[j] = fr.active ? fr.H[0] : 0.0;
      RowX r = c_[j] * jacobian_.row(kTorqueHip + j);
      r[kA + 1 + j] += c_a_[j];
      r[kV + 1 + j] += c_[j] * friction_v_[j];
      jacobian_.row(kCurrentHip + j) = r;
    }
    for (int k = 0; k < 2; ++k) {
      jacobian_.row(kTipVelX + k) = jacobian_times(t_.J_tip[k], kV);
      jacobian_.row(kTipAccX + k) = jacobian_times(t_.J_tip[k], kA);
      for (int a = 0; a < 4; ++a) jacobian_(kTipAccX + k, kZ[a]) += t_.Jdot_v_tip[k].d[a];
    }
    jacobian_.row(kComVelZ) = jacobian_times(t_.J_com[1], kV);
    const RowX f_x = unit(kF), f_z = unit(kF + 1);
    jacobian_.row(kConePlus) = f_x - mu * f_z;
    jacobian_.row(kConeMinus) = -f_x - mu * f_z;
    jacobian_.row(kKneeHeight) = pose_gradient(t_.knee_rel[1], 1.0);
    jacobian_.row(kTipHeight) = pose_gradient(t_.tip_rel[1], 1.0);
    jacobian_.row(kHipAboveTip) = -pose_gradient(t_.tip_rel[1], 0.0);
    jacobian_.row(kTipXFromHip) = pose_gradient(t_.tip_rel[0], 0.0);
    // The ripple's force: the stance solve with B + the rotor terms, no h and no Jdot v,
    // driven by the sawtooth torque (node_quantities).
    ripple_terms_ = t_;
    for (int i = 0; i < 3; ++i) ripple_terms_.h[i] = model::Term2{};
    for (int k = 0; k < 2; ++k) ripple_terms_.Jdot_v_tip[k] = model::Term2{};
    for (int j = 0; j < 2; ++j) ripple_terms_.B[1 + j][1 + j].v += model::rotor_inertia_at_link(m, j);
    const double half = ripple.command_period_s / 2;
    dtau_x_.setZero();
    for (int j = 0; j < 2; ++j) {
      dtau_x_(1 + j, kV + 1 + j) = ripple.kp_nm_per_rad[j] * half;
      dtau_x_(1 + j, kA + 1 + j) = ripple.kd_nm_s_per_rad[j] * half;
    }
    const model::Vec3 dtau = dtau_x_ * x;
    ripple_.compute(ripple_terms_, model::ContactMode::kStance, dtau);
    Eigen::Matrix<double, 2, kNx> df = ripple_.jacobian.bottomRows<2>().leftCols<3>() * selector(0) +
                                       ripple_.jacobian.bottomRows<2>().rightCols<3>() * dtau_x_;
    const RowX hi_x = f_x + df.row(0), hi_z = f_z + df.row(1), lo_x = f_x - df.row(0), lo_z = f_z - df.row(1);
    jacobian_.row(kRippleConePlusHi) = hi_x - mu * hi_z;
    jacobian_.row(kRippleConeMinusHi) = -hi_x - mu * hi_z;
    jacobian_.row(kRippleConePlusLo) = lo_x - mu * lo_z;
    jacobian_.row(kRippleConeMinusLo) = -lo_x - mu * lo_z;
    jacobian_.row(kRippleNormalHi) = hi_z;
    jacobian_.row(kRippleNormalLo) = lo_z;
  }
  const Eigen::Matrix<double, kNq, kNx>& jacobian() const { return jacobian_; }
  double current(int j) const {
    const model::Vec3 tau = torques();
    return model::current_for_torque<double>(m_, j, tau[1 + j], x_[kV + 1 + j], x_[kA + 1 + j]);
  }

  /// Hessian over x of pi . quantities.
  MatX weighted_hessian(const Eigen::Matrix<double, kNq, 1>& pi) const {
    MatX H = MatX::Zero();
    // Torques and currents: i_q,j = c (tau_{1+j} + rotor a + friction(v)).
    const model::Vec3 omega(pi[kGuideForce], pi[kTorqueHip] + c_[0] * pi[kCurrentHip],
                            pi[kTorqueKnee] + c_[1] * pi[kCurrentKnee]);
    add_torque_hessian(omega, H);
    for (int j = 0; j < 2; ++j) H(kV + 1 + j, kV + 1 + j) += pi[kCurrentHip + j] * c_[j] * friction_vv_[j];
    // Tip velocity and acceleration, CoM vertical velocity: J(q) v, J(q) a + Jdot v.
    for (int k = 0; k < 2; ++k) {
      add_jacobian_times_hessian(t_.J_tip[k], kV, pi[kTipVelX + k], H);
      add_jacobian_times_hessian(t_.J_tip[k], kA, pi[kTipAccX + k], H);
      add_term_hessian(t_.Jdot_v_tip[k], pi[kTipAccX + k], H);
    }
    add_jacobian_times_hessian(t_.J_com[1], kV, pi[kComVelZ], H);
    add_term_hessian(t_.knee_rel[1], pi[kKneeHeight], H);
    add_term_hessian(t_.tip_rel[1], pi[kTipHeight] - pi[kHipAboveTip], H);
    add_term_hessian(t_.tip_rel[0], pi[kTipXFromHip], H);
    // The ripple: weights on df through hi = f + df and lo = f - df.
    const double mu = mu_;
    const model::Vec2 w_df(pi[kRippleConePlusHi] - pi[kRippleConeMinusHi] - pi[kRippleConePlusLo] + pi[kRippleConeMinusLo],
                           -mu * (pi[kRippleConePlusHi] + pi[kRippleConeMinusHi]) +
                               mu * (pi[kRippleConePlusLo] + pi[kRippleConeMinusLo]) + pi[kRippleNormalHi] -
                               pi[kRippleNormalLo]);
    if (w_df != model::Vec2::Zero()) {
      Eigen::Matrix<double, 9, kNx> T = Eigen::Matrix<double, 9, kNx>::Zero();
      T.topRows<3>() = selector(0);
      T.bottomRows<3>() = dtau_x_;
      H += T.transpose() * ripple_.weighted_hessian(model::Vec3::Zero(), w_df) * T;
    }
    return H;
  }
  /// The per-joint current's derivatives, for the family's energy cost: Hessian of rho . i_q.
  void add_current_hessian(const model::Vec2& rho, MatX& H) const {
    add_torque_hessian(model::Vec3(0.0, c_[0] * rho[0], c_[1] * rho[1]), H);
    for (int j = 0; j < 2; ++j) H(kV + 1 + j, kV + 1 + j) += rho[j] * c_[j] * friction_vv_[j];
  }

 private:
  static RowX unit(int i) {
    RowX r = RowX::Zero();
    r[i] = 1.0;
    return r;
  }
  // 3 x 11 selection of q (offset 0), v (3) or a (6).
  static Eigen::Matrix<double, 3, kNx> selector(int offset) {
    Eigen::Matrix<double, 3, kNx> S = Eigen::Matrix<double, 3, kNx>::Zero();
    S.block<3, 3>(0, offset).setIdentity();
    return S;
  }
  model::Vec3 torques() const {
    model::Vec3 tau;
    for (int i = 0; i < 3; ++i) {
      tau[i] = t_.h[i].v;
      for (int j = 0; j < 3; ++j) tau[i] += t_.b(i, j).v * x_[kA + j];
      for (int k = 0; k < 2; ++k) tau[i] -= t_.J_tip[k][i].v * x_[kF + k];
    }
    return tau;
  }
  // tau_i = sum_j B_ij a_j + h_i - sum_k J_ki f_k.
  RowX torque_gradient(int i) const {
    RowX r = RowX::Zero();
    for (int a = 0; a < 4; ++a) r[kZ[a]] = t_.h[i].d[a];
    for (int a = 0; a < 2; ++a) {
      for (int j = 0; j < 3; ++j) r[kZ[a]] += t_.b(i, j).d[a] * x_[kA + j];
      for (int k = 0; k < 2; ++k) r[kZ[a]] -= t_.J_tip[k][i].d[a] * x_[kF + k];
    }
    for (int j = 0; j < 3; ++j) r[kA + j] = t_.b(i, j).v;
    for (int k = 0; k < 2; ++k) r[kF + k] = -t_.J_tip[k][i].v;
    return r;
  }
  void add_torque_hessian(const model::Vec3& omega, MatX& H) const {
    for (int i = 0; i < 3; ++i) {
      if (omega[i] == 0.0) continue;
      add_term_hessian(t_.h[i], omega[i], H);
      for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 2; ++b) {
          double e = 0.0;
          for (int j = 0; j < 3; ++j) e += t_.b(i, j).second(a, b) * x_[kA + j];
          for (int k = 0; k < 2; ++k) e -= t_.J_tip[k][i].second(a, b) * x_[kF + k];
          H(kZ[a], kZ[b]) += omega[i] * e;
        }
        for (int j = 0; j < 3; ++j) {
          const double e = omega[i] * t_.b(i, j).d[a];
          H(kZ[a], kA + j) += e, H(kA + j, kZ[a]) += e;
        }
        for (int k = 0; k < 2; ++k) {
          const double e = -omega[i] * t_.J_tip[k][i].d[a];
          H(kZ[a], kF + k) += e, H(kF + k, kZ[a]) += e;
        }
      }
    }
  }
  // Row of sum_i J_i(q) y_i (y = v or a at `offset`) over x.
  RowX jacobian_times(const model::Term2 (&J)[3], int offset) const {
    RowX r = RowX::Zero();
    for (int i = 0; i < 3; ++i) {
      r[offset + i] = J[i].v;
      for (int a = 0; a < 2; ++a) r[kZ[a]] += J[i].d[a] * x_[offset + i];
    }
    return r;
  }
  void add_jacobian_times_hessian(const model::Term2 (&J)[3], int offset, double weight, MatX& H) const {
    if (weight == 0.0) return;
    for (int i = 0; i < 3; ++i)
      for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 2; ++b) H(kZ[a], kZ[b]) += weight * J[i].second(a, b) * x_[offset + i];
        const double e = weight * J[i].d[a];
        H(kZ[a], offset + i) += e, H(offset + i, kZ[a]) += e;
      }
  }
  static void add_term_hessian(const model::Term2& t, double weight, MatX& H) {
    if (weight == 0.0) return;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) H(kZ[a], kZ[b]) += weight * t.second(a, b);
  }
  RowX pose_gradient(const model::Term2& t, double z_base) const {
    RowX r = RowX::Zero();
    r[0] = z_base;
    for (int a = 0; a < 2; ++a) r[kZ[a]] = t.d[a];
    return r;
  }

  const model::Model& m_;
  double mu_;
  VecX x_;
  model::LegTerms t_, ripple_terms_;
  Eigen::Matrix<double, kNq, kNx> jacobian_;
  Eigen::Matrix<double, 3, kNx> dtau_x_;
  double c_[2], c_a_[2], friction_v_[2], friction_vv_[2];
  model::ForwardDynamicsPoint ripple_;  ///< the ripple's stance solve
};
}  // namespace

void takeoff_stage_derivatives(const model::Model& m, const model::LegTermsParameters& p, const TakeoffSettings& s,
                               bool stance, bool last, const VecW& w_scaled, double cost_weight, const VecX& dynamics_weights,
                               const Eigen::Matrix<double, kNq, 1>& quantity_weights, bool with_hessian,
                               TakeoffStageDerivatives& out) {
  VecW w;
  for (int i = 0; i < kNw; ++i) w[i] = w_scaled[i] * kTakeoffScale[i];
  const VecX x = w.head<kNx>();
  MatW H = MatW::Zero();
  VecW cost = VecW::Zero();
  const NodeQuantities node(m, p, s.design_friction_coefficient, s.tracking, x);
  Eigen::Matrix<double, kNq, 1> pi = quantity_weights;
  out.dynamics_jacobian.setZero();
  if (last) {  // the apex tip height, maximised (the family: a constraint, no cost)
    const model::Term2 tip_rel_z = [&] {
      model::LegTerms t;
      model::leg_terms(m, p, x.segment<3>(0), x.segment<3>(kV), t);
      return t.tip_rel[1];
    }();
    if (!s.targets_height()) {
      cost[0] = -1.0;
      for (int a = 0; a < 2; ++a) cost[kZ[a]] = -tip_rel_z.d[a];
      if (with_hessian)
        for (int a = 0; a < 2; ++a)
          for (int b = 0; b < 2; ++b) H(kZ[a], kZ[b]) -= cost_weight * tip_rel_z.second(a, b);
    }
  } else {
    const int dt_index = stance ? kDt : kDt + 1;
    const double dt = w[dt_index];
    // Running cost dt * sum (takeoff.cpp's running_cost).
    VecW sum_w = VecW::Zero();
    double sum = 0.0;
    auto square = [&](int first, int n, double weight) {
      for (int i = first; i < first + n; ++i) {
        sum += weight * w[i] * w[i];
        sum_w[i] += 2.0 * weight * w[i];
        H(i, i) += cost_weight * dt * 2.0 * weight;
      }
    };
    square(kF, 2, s.w_force);
    square(kYank, 2, s.w_yank);
    square(kV, 3, s.w_velocity);
    square(kA, 3, s.w_acceleration);
    square(kJerk, 3, s.w_jerk);
    if (s.targets_height()) {  // minus the battery energy drawn, per kTakeoffEnergyScaleJ
      const NodeQuantities currents(m, p, m.config.friction_coefficient, TrackingRipple{}, x);
      model::Vec2 rho;
      for (int j = 0; j < 2; ++j) {
        using D2 = model::ad::Dual2<2>;
        const D2 power = model::battery_power_w<D2>(m.config.actuators[j], D2::variable(currents.current(j), 0), D2(0.0),
                                                    D2::variable(x[kV + 1 + j], 1));
        const double scale = -1.0 / kTakeoffEnergyScaleJ;
        sum += scale * power.v;
        Eigen::Matrix<double, 2, kNx> A = Eigen::Matrix<double, 2, kNx>::Zero();
        A.row(0) = currents.jacobian().row(kCurrentHip + j);
        A(1, kV + 1 + j) = 1.0;
        sum_w.head<kNx>() += scale * (power.G[0] * A.row(0) + power.G[1] * A.row(1)).transpose();
        if (with_hessian) {
          Eigen::Matrix2d P;
          P << power.H[0], power.H[1], power.H[2], power.H[3];
          H.topLeftCorner<kNx, kNx>() += (cost_weight * dt * scale) * A.transpose() * P * A;
          MatX Hc = MatX::Zero();
          rho.setZero();
          rho[j] = cost_weight * dt * scale * power.G[0];
          currents.add_current_hessian(rho, Hc);
          H.topLeftCorner<kNx, kNx>() += Hc;
        }
      }
    }
    cost = dt * sum_w;
    cost[dt_index] += sum;
    if (with_hessian)
      for (int i = 0; i < kNw; ++i) {
        H(i, dt_index) += cost_weight * sum_w[i];
        H(dt_index, i) += cost_weight * sum_w[i];
      }
    // The transition (integrate_interval): linear in (x, u), a polynomial in dt.
    auto& F = out.dynamics_jacobian;
    Eigen::Matrix<double, kNx, 1> n_dt;  // d next / d dt
    const double h2 = dt * dt / 2, h3 = dt * dt * dt / 6;
    for (int i = 0; i < 3; ++i) {
      const double jerk = w[kJerk + i], vel = x[kV + i], acc = x[kA + i];
      F(i, i) = 1.0, F(i, kV + i) = dt, F(i, kA + i) = h2, F(i, kJerk + i) = h3;
      F(kV + i, kV + i) = 1.0, F(kV + i, kA + i) = dt, F(kV + i, kJerk + i) = h2;
      F(kA + i, kA + i) = 1.0, F(kA + i, kJerk + i) = dt;
      n_dt[i] = vel + dt * acc + h2 * jerk;
      n_dt[kV + i] = acc + dt * jerk;
      n_dt[kA + i] = jerk;
    }
    for (int i = 0; i < 2; ++i) {
      F(kF + i, kF + i) = 1.0, F(kF + i, kYank + i) = dt;
      n_dt[kF + i] = w[kYank + i];
    }
    F.col(dt_index) = n_dt;
    if (with_hessian) {
      VecX omega;
      for (int i = 0; i < kNx; ++i) omega[i] = dynamics_weights[i] / kTakeoffScale[i];
      // d^2 (omega . next): (dt, dt) and (dt, x or u) only.
      double dtdt = 0.0;
      VecW cross = VecW::Zero();
      for (int i = 0; i < 3; ++i) {
        const double jerk = w[kJerk + i];
        dtdt += omega[i] * (x[kA + i] + dt * jerk) + omega[kV + i] * jerk;
        cross[kV + i] += omega[i];
        cross[kA + i] += omega[i] * dt + omega[kV + i];
        cross[kJerk + i] += omega[i] * h2 + omega[kV + i] * dt + omega[kA + i];
      }
      for (int i = 0; i < 2; ++i) cross[kYank + i] += omega[kF + i];
      H(dt_index, dt_index) += dtdt;
      for (int i = 0; i < kNw; ++i)
        if (i != dt_index) H(i, dt_index) += cross[i], H(dt_index, i) += cross[i];
    }
    // Back to scaled next states.
    for (int i = 0; i < kNx; ++i) F.row(i) /= kTakeoffScale[i];
  }
  if (with_hessian) H.topLeftCorner<kNx, kNx>() += node.weighted_hessian(pi);
  // Scaled variables.
  for (int j = 0; j < kNw; ++j) {
    const double sj = kTakeoffScale[j];
    out.cost_gradient[j] = cost[j] * sj;
    out.dynamics_jacobian.col(j) *= sj;
    if (with_hessian)
      for (int i = 0; i < kNw; ++i) out.hessian(i, j) = H(i, j) * kTakeoffScale[i] * sj;
  }
  for (int j = 0; j < kNx; ++j) out.quantity_jacobian.col(j) = node.jacobian().col(j) * kTakeoffScale[j];
}

}  // namespace springbok::offline_opt

