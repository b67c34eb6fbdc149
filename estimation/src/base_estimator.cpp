#include "springbok/estimation/base_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace springbok::estimation {

void BaseEstimator::relative_heights(const model::Vec2& q, const model::Vec2& v, double& com_rel, double& vcom_rel,
                                     double& tip_rel, double& vtip_rel) const {
  model::Kinematics& k = k_;
  model::forward_kinematics<double>(m_, model::Vec3(0.0, q[0], q[1]), model::Vec3(0.0, v[0], v[1]), k);
  com_rel = k.com.y();
  tip_rel = k.tip.y();
  vcom_rel = k.J_com.row(1).tail<2>().dot(v);
  vtip_rel = k.J_tip.row(1).tail<2>().dot(v);
}

void BaseEstimator::update_stance(double time_s, const model::Vec2& q, const model::Vec2& v, bool fresh) {
  if (mode_ != BaseMode::kStance) history_size_ = 0;  // a new stance: no history across the flight
  mode_ = BaseMode::kStance;
  q_ = q;
  v_ = v;
  double com_rel, vcom_rel, tip_rel, vtip_rel;
  relative_heights(q, v, com_rel, vcom_rel, tip_rel, vtip_rel);
  z_base_ = -tip_rel;
  vz_base_ = -vtip_rel;
  z_com_ = z_base_ + com_rel;
  vz_com_ = vz_base_ + vcom_rel;
  z_tip_ = 0;
  if (history_size_ > 0 && !(time_s > history_[0].time_s)) {
    history_[0] = {time_s, z_com_, 0.0, fresh};  // the same instant again: replace it
    return;
  }
  for (int i = static_cast<int>(history_.size()) - 1; i > 0; --i) history_[i] = history_[i - 1];
  history_[0] = {time_s, z_com_, 0.0, fresh};
  history_size_ = std::min(history_size_ + 1, static_cast<int>(history_.size()));
}

void BaseEstimator::note_stance_force(double normal_force_n) {
  if (history_size_ > 0) history_[0].normal_force_n = normal_force_n;
}

void BaseEstimator::start_flight(double time_s, double release_n) {
  mode_ = BaseMode::kFlight;
  // The lift-off sample: the latest fresh one with the force still on, within the
  // look-back; else the latest fresh one.
  int lo = -1, latest_fresh = -1;
  for (int i = 0; i <= kMaxBackdateTicks && i < history_size_; ++i) {
    if (!history_[i].fresh) continue;
    if (latest_fresh < 0) latest_fresh = i;
    if (history_[i].normal_force_n >= release_n) {
      lo = i;
      break;
    }
  }
  if (lo < 0) lo = latest_fresh < 0 ? 0 : latest_fresh;
  if (history_size_ == 0) {  // no stance tick seen: leave from the present estimate
    t_lo_ = time_s;
    z_com_lo_ = z_com_;
    vz_com_lo_ = vz_com_;
    return;
  }
  t_lo_ = history_[lo].time_s;
  z_com_lo_ = history_[lo].z_com_m;
  vz_com_lo_ = vz_com_;
  int before = lo + 1;  // the previous fresh sample
  while (before < history_size_ && !history_[before].fresh) ++before;
  if (before < history_size_) {
    const double dt = history_[lo].time_s - history_[before].time_s;
    vz_com_lo_ = (history_[lo].z_com_m - history_[before].z_com_m) / dt - 0.5 * m_.gravity_mps2 * dt;
  }
}

void BaseEstimator::update_flight(double time_s, const model::Vec2& q, const model::Vec2& v) {
  q_ = q;
  v_ = v;
  const double g = m_.gravity_mps2;
  const double t = time_s - t_lo_;
  z_com_ = z_com_lo_ + vz_com_lo_ * t - 0.5 * g * t * t;
  vz_com_ = vz_com_lo_ - g * t;
  double com_rel, vcom_rel, tip_rel, vtip_rel;
  relative_heights(q, v, com_rel, vcom_rel, tip_rel, vtip_rel);
  z_base_ = z_com_ - com_rel;
  vz_base_ = vz_com_ - vcom_rel;
  z_tip_ = z_base_ + tip_rel;
  // The ground is impenetrable: early in the flight, a ballistic estimate that puts the
  // tip below it means the foot is still on the ground (released below the detector's
  // threshold, the leg sliding out on a few N: up to 15 ms seen, 31 mm of apex error).
  // The flight starts again from the stance kinematics of this tick.
  if (z_tip_ < -kRelaunchDepthM && time_s - t_lo_ <= kRelaunchWindowS) {
    mode_ = BaseMode::kStance;  // keeps the stance history of before the release
    update_stance(time_s, q, v);
    start_flight(time_s, std::numeric_limits<double>::infinity());  // from this tick
  }
}

BallisticPrediction BaseEstimator::predict(const model::Vec2& q_landing) const {
  const double g = m_.gravity_mps2;
  BallisticPrediction p;
  p.apex_time_s = t_lo_ + vz_com_lo_ / g;
  p.apex_com_height_m = z_com_lo_ + 0.5 * vz_com_lo_ * vz_com_lo_ / g;
  double com_rel, vcom_rel, tip_rel, vtip_rel;
  relative_heights(q_landing, model::Vec2::Zero(), com_rel, vcom_rel, tip_rel, vtip_rel);
  const double z_com_td = com_rel - tip_rel;  // CoM height with the tip on the ground
  const double drop = p.apex_com_height_m - z_com_td;
  const double fall = drop > 0 ? std::sqrt(2.0 * drop / g) : 0.0;
  p.touchdown_time_s = p.apex_time_s + fall;
  p.impact_velocity_mps = g * fall;
  return p;
}

}  // namespace springbok::estimation
