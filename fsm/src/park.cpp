// The controlled stop (Phase::kPark, docs/executive.md "The controlled stop"): a Stop in
// Settle or Stance does not let the leg fold. Damped at the stance's crouch (the knee at
// ~1.9 rad holds ~32 Nm of the weight) the leg folds onto the knee's end stop at ~4 rad/s.
// What carries the leg without the motors is its own structure: on the line of poses
// that keep the stuck foot where it is (on the guide the hip moves vertically only),
// straightening the knee takes the ground force's lever off the joints, and within the
// joints' static friction the gearboxes hold the rest. So the leg stands up, along the
// foot's line, to the most bent pose whose hold torques are within
// park.max_friction_fraction of each joint's static friction (the awesome leg: knee
// ~0.2 rad, 1.2 / 4.1 Nm against 3.24 / 10.72 Nm), holds it, fades the stiffness and
// the hold torque out, and passes to Passive once still.
#include <algorithm>
#include <cmath>

#include "springbok/fsm/executive.hpp"
#include "springbok/trajectories/stance_placement.hpp"

namespace springbok::fsm {

using model::Vec2;

namespace {
/// The minimum-jerk blend on [0, T] (held at its ends outside) and ds/dt.
void blend(double t, double T, double& s, double& ds_dt) {
  const double x = std::clamp(t / T, 0.0, 1.0);
  s = x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
  ds_dt = t <= 0 || t >= T ? 0.0 : 30.0 * x * x * (1.0 - x) * (1.0 - x) / T;
}
}  // namespace

Vec2 Executive::park_pose(const Vec2& from) {
  const double tip_x = trajectories::tip_x_from_hip_m(model_, from.data());
  const double bend_sign = from[1] >= 0 ? 1.0 : -1.0;
  const model::JointConfig& hip = model_.config.joints[0];
  Vec2 q = from, best = from;
  // From the knee's present bend towards straight, in steps small against the pose's
  // torque gradient (~20 Nm/rad on the knee: 0.01 rad is 0.2 Nm); the hip keeps the foot
  // where it is (Newton on tip x, whose hip derivative is the femur's and shin's levers).
  constexpr double kStepRad = 0.01;
  for (double bend = std::abs(from[1]); bend >= config_.park.min_knee_bend_rad; bend -= kStepRad) {
    q[1] = bend_sign * bend;
    for (int it = 0; it < 20; ++it) {
      constexpr double kH = 1e-6;
      const double qp[2] = {q[0] + kH, q[1]}, qm[2] = {q[0] - kH, q[1]};
      const double slope = (trajectories::tip_x_from_hip_m(model_, qp) - trajectories::tip_x_from_hip_m(model_, qm)) / (2 * kH);
      const double err = trajectories::tip_x_from_hip_m(model_, q.data()) - tip_x;
      if (std::abs(err) < 1e-9 || std::abs(slope) < 1e-6) break;
      q[0] = std::clamp(q[0] - err / slope, hip.position_min_rad, hip.position_max_rad);
    }
    best = q;
    const Vec2 tau = stance_hold_torque(q);
    bool held = true;
    for (int j = 0; j < 2; ++j)
      held = held && std::abs(tau[j]) <= config_.park.max_friction_fraction * model_.config.actuators[j].static_friction_nm;
    if (held) break;
  }
  return best;  // none held: the straightest pose tried, where the torques are least
}

void Executive::enter_park() {
  park_from_q_ = q_;
  park_q_ = park_pose(q_);
  park_move_s_ = std::max(config_.park.duration_s, unloading_duration_s(park_from_q_, park_q_));
  for (int j = 0; j < 2; ++j)
    park_move_s_ = std::max(park_move_s_, min_jerk_within_speed_guard_s(j, std::abs(park_q_[j] - park_from_q_[j])));
  park_still_s_ = 0;
}

void Executive::run_park() {
  const auto& p = config_.park;
  const Gains& g = config_.settle.gains;
  const double t = elapsed() + 0.5 * config_.tick_s;
  double s, ds;
  blend(t, park_move_s_, s, ds);
  const Vec2 q = park_from_q_ + s * (park_q_ - park_from_q_);
  const Vec2 v = ds * (park_q_ - park_from_q_);
  // After the move and its hold, the stiffness and the hold torque fade out together
  // (the damping stays): what then carries the leg is its structure and friction.
  double fade, dfade;
  blend(t - park_move_s_ - p.hold_s, p.release_s, fade, dfade);
  const Vec2 ff = (1.0 - fade) * stance_hold_torque(q);
  for (int j = 0; j < 2; ++j)
    cmd_[j] = JointCommand{q[j], v[j], (1.0 - fade) * g.kp_nm_per_rad[j], g.kd_nm_s_per_rad[j], ff[j]};
}

Event Executive::check_park() {
  const auto& p = config_.park;
  const double released_s = elapsed() - park_move_s_ - p.hold_s - p.release_s;
  if (released_s < 0) return Event::kNone;
  park_still_s_ = joints_still() ? park_still_s_ + dt_s_ : 0.0;
  return park_still_s_ >= config_.braking.rest_hold_s || released_s >= p.rest_timeout_s ? Event::kParked : Event::kNone;
}

}  // namespace springbok::fsm
