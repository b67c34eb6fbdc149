#pragma once
// Friction calibration (paper eqs. 3-4): K_fs and K_fd of each joint by linear least
// squares from a logged excitation run with the base held on the guide.
//
// The rotor-side balance (model/actuator.hpp), with the rotor inertia in B as it
// physically is:
//   Kt i_q / eta - [B(q) a + h(q, v)]_joint = K_fs signh(k v) + K_fd v
// The left side comes from the measured i_q and the rigid-body inverse dynamics of
// model/ (base held: v_z = a_z = 0); the right side is model::friction_torque, linear
// in (K_fs, K_fd) for the configured smoothing k. Joint velocity and acceleration are
// not measured well enough at 1 kHz (the drive's velocity is filtered, so it lags), so
// they come from a zero-phase local cubic fit to the logged positions, which the
// offline fit can afford: it sees the whole log.
//
// Timing: a drive's reply at tick t_i reports the current that acted since the
// previous tick's command (the new command takes effect after the reply). With an
// excitation sent as feed-forward only (leg_sim excite), that current was constant
// over (t_{i-1}, t_i], so the balance is evaluated at that interval's midpoint.
#include <array>
#include <string>
#include <vector>

#include "springbok/model/leg_config.hpp"

namespace springbok::offline_opt {

/// The measured signals of an excitation run, as the log gives them (hip, knee).
struct ExcitationLog {
  std::string source;
  std::vector<double> time_s;
  std::vector<std::array<double, 2>> position_rad, current_a;
};

/// Reads the excitation CSV (header `time_s,q_hip_rad,q_knee_rad,iq_hip_a,iq_knee_a`,
/// more columns allowed, lines starting with '#' skipped). Bad input (a missing file or
/// column, a non-number, time not increasing) throws model::ConfigError naming the
/// file, line and column.
ExcitationLog read_excitation_csv(const std::string& path);

struct FrictionFitOptions {
  /// Half-width of the local cubic fit [samples]: at 1 kHz, +-20 ms. Wide enough to
  /// average the encoder quantisation (7.7e-6 rad) down for the acceleration, narrow
  /// against the excitation's fastest period (~0.6 s), whose curvature bias on a over
  /// +-20 ms is ~ (w h)^2 / 10 ~ 4e-3 relative.
  int half_window_samples = 20;
  /// Samples with |v| below this carry the static friction's smooth transition,
  /// where a small velocity error moves signh(k v) the most; they are left out [rad/s].
  double min_speed_rad_per_s = 0.1;
  /// Where in the tick before it a current sample applies, as a fraction of the tick
  /// back from the sample: 0.5 is the midpoint (see the timing note above).
  double current_sample_offset_ticks = 0.5;
};

struct JointFrictionFit {
  double static_friction_nm = 0;              ///< K_fs
  double viscous_friction_nm_s_per_rad = 0;   ///< K_fd
  double static_std_error_nm = 0;             ///< from the residual and (A^T A)^-1
  double viscous_std_error_nm_s_per_rad = 0;
  double residual_rms_nm = 0;
  int samples = 0;
  double max_speed_rad_per_s = 0;             ///< how far the log explored
};

struct FrictionFit {
  std::array<JointFrictionFit, 2> joints;  ///< hip, knee
};

/// Fits both joints; throws std::invalid_argument when the log is too short or does
/// not move a joint both ways through speeds that separate K_fs from K_fd.
FrictionFit fit_friction(const model::LegConfig& leg, const ExcitationLog& log, const FrictionFitOptions& options = {});

}  // namespace springbok::offline_opt
