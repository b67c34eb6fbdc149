#pragma once
// Base height and vertical velocity on the guide, which has no sensor: from the leg's
// kinematics while the tip is on the ground (the tip is the ground point z = 0), and
// ballistic in flight. In flight the CoM, not the base, is ballistic (the swinging
// leg moves the base relative to it), so the estimator carries the CoM from lift-off
// and derives the base from it and the measured joints. Also the apex and the
// touchdown it implies for a given landing pose. No heap, no clock.
#include "springbok/model/leg_model.hpp"

namespace springbok::estimation {

enum class BaseMode : unsigned char { kStance, kFlight };

struct BallisticPrediction {
  double apex_time_s = 0;            ///< CoM vertical velocity zero
  double apex_com_height_m = 0;
  double touchdown_time_s = 0;       ///< tip reaches z = 0 with the given pose held
  double impact_velocity_mps = 0;    ///< downward speed of the CoM (= tip, pose held) then
};

class BaseEstimator {
 public:
  explicit BaseEstimator(const model::Model& m) : m_(m) {}
  /// Back to the constructed state (stance, nothing seen yet).
  void reset() {
    mode_ = BaseMode::kStance;
    q_.setZero();
    v_.setZero();
    z_base_ = vz_base_ = z_com_ = vz_com_ = z_tip_ = 0;
    t_lo_ = z_com_lo_ = vz_com_lo_ = t_now_ = t_prev_ = z_com_prev_ = 0;
    has_prev_ = false;
  }

  /// Tip on the ground: z_base and its rate from the joints alone.
  void update_stance(double time_s, const model::Vec2& q_rad, const model::Vec2& v_rad_per_s);
  /// Switches to flight at `time_s`, the CoM leaving from the last stance estimate.
  /// Its velocity comes from the difference of the last two stance CoM heights (the
  /// encoders' positions carry no filter lag, the drives' velocities ~1 ms of it, worth
  /// ~0.07 m/s at take-off), advanced half a tick at -g: at lift-off the ground force
  /// is ~0 (below the release threshold: within 0.5 ms x 50 N / 12 kg = 2 mm/s).
  void start_flight(double time_s);
  /// Flight: the CoM falls freely since start_flight; the base follows from the joints.
  void update_flight(double time_s, const model::Vec2& q_rad, const model::Vec2& v_rad_per_s);

  BaseMode mode() const { return mode_; }
  double base_height_m() const { return z_base_; }
  double base_velocity_mps() const { return vz_base_; }
  double com_height_m() const { return z_com_; }
  double com_velocity_mps() const { return vz_com_; }
  /// Tip height above the ground estimate (zero in stance by definition).
  double tip_height_m() const { return z_tip_; }
  /// Full state [z_base, q_hip, q_knee] and its rate for the observer.
  model::Vec3 q() const { return {z_base_, q_[0], q_[1]}; }
  model::Vec3 v() const { return {vz_base_, v_[0], v_[1]}; }

  /// From the lift-off state: apex, and the touchdown with joints held at `q_landing`.
  BallisticPrediction predict(const model::Vec2& q_landing_rad) const;
  double liftoff_time_s() const { return t_lo_; }

 private:
  /// CoM and tip heights relative to the base, and their joint Jacobian rows.
  void relative_heights(const model::Vec2& q, const model::Vec2& v, double& com_rel, double& vcom_rel,
                        double& tip_rel, double& vtip_rel) const;
  const model::Model& m_;
  mutable model::Kinematics k_;  ///< workspace
  BaseMode mode_ = BaseMode::kStance;
  model::Vec2 q_ = model::Vec2::Zero(), v_ = model::Vec2::Zero();
  double z_base_ = 0, vz_base_ = 0, z_com_ = 0, vz_com_ = 0, z_tip_ = 0;
  double t_lo_ = 0, z_com_lo_ = 0, vz_com_lo_ = 0;
  double t_now_ = 0, t_prev_ = 0, z_com_prev_ = 0;  ///< this and the previous stance tick
  bool has_prev_ = false;
};

}  // namespace springbok::estimation
