#include "springbok/estimation/momentum_observer.hpp"

#include <cmath>

#include "springbok/model/actuator.hpp"

namespace springbok::estimation {

Vec3 joint_torque_from_current(const model::Model& m, const model::Vec2& current_a, const Vec3& v) {
  Vec3 tau = Vec3::Zero();
  for (int j = 0; j < 2; ++j) tau[j + 1] = model::torque_for_current<double>(m, j, current_a[j], v[j + 1], 0.0);
  return tau;
}

MomentumObserver::MomentumObserver(const model::Model& m, double gain_per_s) : m_(m), gain_per_s_(gain_per_s) {}

Vec3 MomentumObserver::momentum_drift(const Vec3& q, const Vec3& v) {
  constexpr double kStepS = 1e-4;
  model::compute_dynamics_terms<double>(m_, Vec3(q + kStepS * v), v, d_);
  const model::Mat3 B_plus = d_.B;
  model::compute_dynamics_terms<double>(m_, Vec3(q - kStepS * v), v, d_);
  const model::Mat3 B_minus = d_.B;
  model::compute_dynamics_terms<double>(m_, q, v, d_);  // leaves d_ at (q, v) for the caller
  return (B_plus - B_minus) * v / (2.0 * kStepS) - d_.h;
}

void MomentumObserver::reset() { initialised_ = false; }

void MomentumObserver::update(const Vec3& q, const Vec3& v, const model::Vec2& current_a, double dt_s) {
  tau_ = joint_torque_from_current(m_, current_a, v);
  const Vec3 u = tau_ + momentum_drift(q, v);
  const Vec3 p = d_.B * v;
  Jj_ = d_.kin.J_tip.rightCols<2>();
  det_ = Jj_(0, 0) * Jj_(1, 1) - Jj_(0, 1) * Jj_(1, 0);
  if (!initialised_) {
    p0_ = p;
    integral_.setZero();
    r_.setZero();
    r_prev_.setZero();
    dt_s_ = 0;
    u_prev_ = u;
    initialised_ = true;
    return;
  }
  r_prev_ = r_;
  dt_s_ = dt_s;
  // Implicit in r (I_k = I_{k-1} + (u_avg + r_k) dt): the discrete filter's pole is
  // 1 / (1 + K dt), stable and non-oscillating for every gain.
  const Vec3 known = integral_ + 0.5 * (u + u_prev_) * dt_s;
  r_ = gain_per_s_ / (1.0 + gain_per_s_ * dt_s) * (p - p0_ - known);
  integral_ = known + r_ * dt_s;
  u_prev_ = u;
}

Vec3 MomentumObserver::tick_mean_residual() const {
  // From the scheme: p_k - p_{k-1} = (u_avg + f) dt and r_k (1 + K dt) / K - r_{k-1} / K
  // = p_k - p_{k-1} - u_avg dt.
  if (!(dt_s_ > 0)) return r_;
  const double kdt = gain_per_s_ * dt_s_;
  return ((1.0 + kdt) * r_ - r_prev_) / kdt;
}

Vec2 MomentumObserver::force_from_joint_rows_n() const {
  // Below 1e-4 m^2 (links 0.30 and 0.45 m: sin of the knee angle below ~7e-4) the
  // inversion amplifies the residual's noise more than a thousandfold.
  if (!(std::abs(det_) > 1e-4)) return Vec2::Zero();
  return model::detail::inverse2<double>(model::Mat2(Jj_.transpose())) * r_.tail<2>();
}

}  // namespace springbok::estimation
