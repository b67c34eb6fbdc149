#pragma once
// Generalised-momentum observer of the ground force on the tip (De Luca's residual),
// on the full 3-DOF state [z_base, q_hip, q_knee]: the joints are measured, the base
// comes from BaseEstimator (the guide has no sensor). With p = B(q) v,
//   dp/dt = tau + (Bdot v - h) + J_tip^T f,
// and the residual r = K (p - p(0) - int (tau + Bdot v - h + r) dt) follows J_tip^T f
// through a first-order lag of time constant 1/K. tau is what the measured i_q makes
// through model/'s actuator model (Kt i_q / eta - friction). Fixed-size, no heap.
#include "springbok/model/leg_model.hpp"

namespace springbok::estimation {

using model::Vec2;
using model::Vec3;

class MomentumObserver {
 public:
  /// `m` must carry the rotor inertia in B (the generalised joint torque is then the
  /// drive torque minus friction, as torque_for_current gives it). `gain_per_s` is K.
  MomentumObserver(const model::Model& m, double gain_per_s);

  /// The next update restarts the integral: the residual is zero at that state.
  void reset();
  /// One tick of length dt_s with the state and the joint currents at its end.
  void update(const Vec3& q, const Vec3& v, const model::Vec2& current_a, double dt_s);

  bool initialised() const { return initialised_; }
  /// J_tip^T f as the observer sees it [N, Nm, Nm].
  const Vec3& residual() const { return r_; }
  /// The last tick's mean J_tip^T f without the filter's lag: the momentum balance over
  /// that tick alone, ((1 + K dt) r_k - r_{k-1}) / (K dt) (exact for the discrete
  /// filter). Its noise is ~sqrt(1 + (1 + K dt)^2) / (K dt) times r's (2.2x at K dt = 1):
  /// for looking back at when the force went, not for the detector.
  Vec3 tick_mean_residual() const;
  /// Ground force from the guide's row: r[0] = f_z exactly (J_tip's base column is
  /// (0, 1)). Meaningful when the base velocity is measured independently of a
  /// flight model, i.e. from stance kinematics.
  double normal_force_from_guide_row_n() const { return r_[0]; }
  /// Ground force (x, z) from the two joint rows, J_j^T f = r_j with J_j the tip
  /// Jacobian's joint columns; zero when J_j is near singular (leg straight).
  Vec2 force_from_joint_rows_n() const;
  /// |det J_j| [m^2] of the last update, to judge the joint-row force.
  double joint_jacobian_det_m2() const { return det_; }
  /// The generalised torque the currents explain [N, Nm, Nm] (tau[0] = 0).
  const Vec3& explained_torque() const { return tau_; }

  /// Bdot v - h by a central difference of B along v (B is smooth, trigonometric in
  /// q; the step is 1e-4 s of motion: truncation ~1e-8, round-off ~1e-12 relative).
  Vec3 momentum_drift(const Vec3& q, const Vec3& v);

 private:
  const model::Model& m_;
  double gain_per_s_;
  model::Data d_;
  Vec3 p0_ = Vec3::Zero();         ///< momentum at reset
  Vec3 integral_ = Vec3::Zero();   ///< int (tau + Bdot v - h + r) dt since reset
  Vec3 r_ = Vec3::Zero();
  Vec3 r_prev_ = Vec3::Zero();     ///< r of the tick before
  double dt_s_ = 0;                ///< the last tick's length
  Vec3 tau_ = Vec3::Zero();
  Vec3 u_prev_ = Vec3::Zero();     ///< tau + Bdot v - h of the previous tick (trapezoid)
  model::Mat2 Jj_ = model::Mat2::Identity();
  double det_ = 1;
  bool initialised_ = false;
};

/// Generalised joint torque from measured i_q: Kt i_q / eta - friction(qdot), the
/// rotor inertia being in B (model/actuator.hpp).
Vec3 joint_torque_from_current(const model::Model& m, const model::Vec2& current_a, const Vec3& v);

}  // namespace springbok::estimation
