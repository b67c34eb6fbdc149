#pragma once
// The friction-calibration excitation (paper Sec. II, eqs. 3-4): the base held on the
// guide with the leg in the air, each joint tracking a smooth two-sine position
// profile by a joint impedance, so that the log sweeps both directions and a wide
// range of speeds. `leg_sim excite` logs what the drives report; `offline_opt
// calibrate-friction` fits K_fs and K_fd from it.
#include <array>
#include <vector>

#include "springbok/sim/leg_sim.hpp"

namespace springbok::sim {

struct ExcitationSpec {
  double duration_s = 30.0;
  double hip_height_m = 1.0;  ///< the base's clamp height: above the leg's reach (0.751 m)
  /// q_ref_j(t) = centre_j + e(t) sum_k amplitude_jk sin(2 pi frequency_jk t),
  /// e(t) a smooth 1 s fade-in (no jolt at the start). The frequencies are not in
  /// simple ratios, so the two joints' speeds decorrelate over the log. Peak speeds
  /// ~4 rad/s (hip) and ~5 rad/s (knee): K_fd v reaches 2-3x K_fs, which separates them.
  std::array<double, 2> centre_rad{0.4, 1.0};
  std::array<std::array<double, 2>, 2> amplitude_rad{{{0.7, 0.35}, {0.6, 0.3}}};
  std::array<std::array<double, 2>, 2> frequency_hz{{{0.37, 1.13}, {0.53, 1.61}}};
  /// The tracking runs on the leg computer at 1 kHz and is sent as feed-forward only
  /// (kp = kd = 0 on the drive): tau = [B a_ref + h]_joints(q_ref, v_ref) + kp (q_ref - q)
  /// + kd (v_ref - v) from the tick's readings. The drive's current is then constant
  /// over each tick, and the reply at a tick reports exactly what acted over the tick
  /// before it. (Drive-side PD would act continuously on a reference held for the tick:
  /// its torque falls by kp v dt over the tick, and the reply samples the end of that
  /// sawtooth, kp v dt / 2 below its mean, which a fit reads as viscous friction:
  /// -2.5 % on K_fd at kp 150.)
  std::array<double, 2> kp_nm_per_rad{150.0, 150.0};
  std::array<double, 2> kd_nm_s_per_rad{5.0, 5.0};
  double fade_in_s = 1.0;
};

/// What the leg computer would log at each tick: the drives' replies.
struct ExcitationSample {
  double time_s = 0;
  std::array<double, 2> position_rad{}, velocity_rad_per_s{}, current_a{};
  std::array<bool, 2> fresh{};
};

/// Tracks the profile (see ExcitationSpec::kp_nm_per_rad); records every tick's readings.
class ExcitationController final : public Controller {
 public:
  ExcitationController(const ExcitationSpec& spec, const model::Model& model);
  JointCommands step(const SensorReadings& readings) override;
  const std::vector<ExcitationSample>& samples() const { return samples_; }
  /// The reference at t (position, velocity and acceleration of each joint).
  void reference(double t, std::array<double, 2>& q, std::array<double, 2>& v, std::array<double, 2>& a) const;

 private:
  ExcitationSpec spec_;
  const model::Model& model_;
  model::Data data_;
  std::vector<ExcitationSample> samples_;
};

/// At rest at the profile's start, the base at spec.hip_height_m.
LegState excitation_initial_state(const ExcitationSpec& spec);

/// Runs the excitation (base clamped); the controller keeps the log.
RunResult run_excitation(LegSimulator& sim, const ExcitationSpec& spec, ExcitationController& controller);

}  // namespace springbok::sim
