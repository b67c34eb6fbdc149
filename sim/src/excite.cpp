#include "springbok/sim/excite.hpp"

#include <cmath>

namespace springbok::sim {

ExcitationController::ExcitationController(const ExcitationSpec& spec, const model::Model& model)
    : spec_(spec), model_(model) {
  samples_.reserve(static_cast<std::size_t>(spec.duration_s * 1000.0) + 16);
}

void ExcitationController::reference(double t, std::array<double, 2>& q, std::array<double, 2>& v,
                                     std::array<double, 2>& a) const {
  // Fade-in e(t) = smoothstep(t / T) = 3 s^2 - 2 s^3: e' = 6 s (1 - s) / T, e'' = 6 (1 - 2 s) / T^2.
  const double T = spec_.fade_in_s;
  const bool fading = T > 0 && t < T;
  const double s = fading ? t / T : 1.0;
  const double e = s * s * (3.0 - 2.0 * s);
  const double de = fading ? 6.0 * s * (1.0 - s) / T : 0.0;
  const double dde = fading ? 6.0 * (1.0 - 2.0 * s) / (T * T) : 0.0;
  for (int j = 0; j < 2; ++j) {
    double f = 0, df = 0, ddf = 0;
    for (int k = 0; k < 2; ++k) {
      const double w = 2.0 * M_PI * spec_.frequency_hz[j][k], A = spec_.amplitude_rad[j][k];
      f += A * std::sin(w * t);
      df += A * w * std::cos(w * t);
      ddf -= A * w * w * std::sin(w * t);
    }
    q[j] = spec_.centre_rad[j] + e * f;
    v[j] = e * df + de * f;
    a[j] = e * ddf + 2.0 * de * df + dde * f;
  }
}

JointCommands ExcitationController::step(const SensorReadings& r) {
  samples_.push_back({r.time_s, r.position_rad, r.velocity_rad_per_s, r.current_a, r.fresh});
  std::array<double, 2> q{}, v{}, a{};
  reference(r.time_s, q, v, a);
  // Rigid-body torque of the reference with the base held (model/'s inverse dynamics).
  const model::Vec3 tau_ref = model::inverse_dynamics<double>(model_, model::Vec3(spec_.hip_height_m, q[0], q[1]),
                                                              model::Vec3(0.0, v[0], v[1]), model::Vec3(0.0, a[0], a[1]),
                                                              model::Vec2::Zero(), data_);
  JointCommands c{};
  for (int j = 0; j < 2; ++j) {
    const double tau = tau_ref[j + 1] + spec_.kp_nm_per_rad[j] * (q[j] - r.position_rad[j]) +
                       spec_.kd_nm_s_per_rad[j] * (v[j] - r.velocity_rad_per_s[j]);
    c[j] = DriveCommand{0.0, 0.0, 0.0, 0.0, tau};
  }
  return c;
}

LegState excitation_initial_state(const ExcitationSpec& spec) {
  LegState s;
  s.q = model::Vec3(spec.hip_height_m, spec.centre_rad[0], spec.centre_rad[1]);
  return s;
}

RunResult run_excitation(LegSimulator& sim, const ExcitationSpec& spec, ExcitationController& controller) {
  RunOptions o;
  o.stop_when_settled = false;
  o.record_log = false;  // the controller keeps what the leg computer would log
  o.base_clamped = true;
  return sim.run(excitation_initial_state(spec), controller, spec.duration_s, o);
}

}  // namespace springbok::sim
