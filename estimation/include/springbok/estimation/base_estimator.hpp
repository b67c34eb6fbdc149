#pragma once
// Base height and vertical velocity on the guide, which has no sensor: from the leg's
// kinematics while the tip is on the ground (the tip is the ground point z = 0), and
// ballistic in flight. In flight the CoM, not the base, is ballistic (the swinging
// leg moves the base relative to it), so the estimator carries the CoM from lift-off
// and derives the base from it and the measured joints. Also the apex and the
// touchdown it implies for a given landing pose. No heap, no clock.
#include <array>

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
    t_lo_ = z_com_lo_ = vz_com_lo_ = 0;
    history_ = {};
    history_size_ = 0;
  }

  /// Tip on the ground: z_base and its rate from the joints alone. `fresh`: both joints
  /// measured this tick (a missed reply is extrapolated by the caller: its position is
  /// off by the speed's filter lag x dt, ~1e-4 m of CoM at take-off, 0.1 m/s if differenced
  /// over one tick, so start_flight never differences across it).
  void update_stance(double time_s, const model::Vec2& q_rad, const model::Vec2& v_rad_per_s, bool fresh = true);
  /// The ground force of the last stance tick (the observer's lag-free tick mean,
  /// MomentumObserver::tick_mean_residual()[0]), after update_stance: for start_flight.
  void note_stance_force(double normal_force_n);
  /// Switches to flight, detected at `time_s`. The detector sees the release through the
  /// observer's lag (at K dt = 1 the residual halves each tick: a force of F that goes
  /// within a tick crosses 50 N log2(F / 50 N) ticks later, 4 for 800 N), and by then
  /// the tip has left the ground and the stance kinematics (tip at z = 0) no longer give
  /// the CoM: 35 um of tip rise over the tick before a detection 2 ms late made 0.03 m/s
  /// of lift-off velocity error. So the flight starts at the latest of the last
  /// kMaxBackdateTicks + 1 fresh stance ticks whose mean ground force was still >=
  /// `release_n` (the latest fresh tick if none was: the tip was sliding on little
  /// force). The CoM's velocity there is the difference of that tick's and the previous
  /// fresh tick's CoM heights (encoder positions carry no filter lag; the drives'
  /// velocities ~1 ms, ~0.07 m/s at take-off), advanced half the span at -g (the force
  /// left for the rest of that tick is below the release threshold: < 0.5 ms x 50 N /
  /// 12 kg = 2 mm/s; over a two-tick span around a missed reply ~0.02 m/s).
  /// `time_s` is the detection's (the start when no stance tick was seen).
  void start_flight(double time_s, double release_n);
  static constexpr int kMaxBackdateTicks = 4;
  /// Flight: a ballistic tip this far below the ground (encoder quantisation ~10 um,
  /// the back-dated lift-off's velocity error ~2 mm/s over the window ~60 um) within
  /// kRelaunchWindowS of the lift-off restarts the flight from the kinematics there.
  static constexpr double kRelaunchDepthM = 1e-4;
  static constexpr double kRelaunchWindowS = 0.03;
  /// Flight: the CoM falls freely since start_flight; the base follows from the joints.
  /// Early in the flight a tip estimated below the ground restarts it (see the .cpp).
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
  /// The last stance ticks, newest first: time, CoM height, mean ground force.
  struct StanceSample {
    double time_s = 0, z_com_m = 0, normal_force_n = 0;
    bool fresh = false;
  };
  std::array<StanceSample, kMaxBackdateTicks + 4> history_{};
  int history_size_ = 0;
};

}  // namespace springbok::estimation
