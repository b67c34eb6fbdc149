#pragma once
// The drive model of the paper (eqs. 2-4, 19): torque constant, gearbox, rotor
// inertia and calibrated link-side friction, and the drive limits. One place for
// these, called by the optimiser, the simulator's drive emulation and the firmware.
//
// Rotor-side balance, divided by eta (eq. 3 with eq. 4):
//   Kt i_q / eta = tau_link + (Ir / eta^2) qddot + K_fs tanh(k qdot) + K_fd qdot
// where tau_link is the torque the joint delivers to the rigid link.
#include <algorithm>
#include <cmath>

#include "springbok/model/leg_model.hpp"

namespace springbok::model {

/// The smooth sign of the friction model, signh(z) = tanh(z). Beyond |z| = 20 tanh is
/// +-1 to within 1e-17; returning the constant there keeps AutoDiff derivatives finite
/// (their tanh' is 1 / cosh^2, whose square overflows to inf / inf for |z| > ~355).
template <class S>
S smooth_sign(const S& z) {
  using std::tanh;
  if (z > S(20.0)) return S(1.0);
  if (z < S(-20.0)) return S(-1.0);
  return tanh(z);
}

/// Friction torque the drive must overcome at link speed `qdot` (opposes motion).
template <class S>
S friction_torque(const ActuatorConfig& a, const S& qdot) {
  return S(a.static_friction_nm) * smooth_sign<S>(S(a.sign_smoothing_s_per_rad) * qdot) +
         S(a.viscous_friction_nm_s_per_rad) * qdot;
}

/// Rotor inertia term at the link, unless the model already carries it in B.
inline double rotor_inertia_at_link(const Model& m, int joint) {
  return m.options.rotor_inertia_in_mass_matrix ? 0.0 : m.reflected_rotor_inertia[joint];
}

/// i_q needed for joint torque `tau` (the generalised torque of the model's dynamics)
/// at link speed qdot and acceleration qddot.
template <class S>
S current_for_torque(const Model& m, int joint, const S& tau, const S& qdot, const S& qddot) {
  const ActuatorConfig& a = m.config.actuators[joint];
  return (tau + rotor_inertia_at_link(m, joint) * qddot + friction_torque(a, qdot)) * a.eta() / a.kt_nm_per_a;
}

/// The inverse: joint torque (generalised, as above) produced by i_q.
template <class S>
S torque_for_current(const Model& m, int joint, const S& iq, const S& qdot, const S& qddot) {
  const ActuatorConfig& a = m.config.actuators[joint];
  return iq * a.kt_nm_per_a / a.eta() - rotor_inertia_at_link(m, joint) * qddot - friction_torque(a, qdot);
}

/// The drive's own torque estimate at its output, the torque field of an MIT reply:
/// the electromagnetic torque through the gear, Kt i_q / eta (no friction, no rotor
/// inertia: the drive does not know them). The firmware recovers i_q from it and the
/// simulated drives report it, both through these two functions.
inline double drive_reported_torque_nm(const Model& m, int joint, double iq) {
  const ActuatorConfig& a = m.config.actuators[joint];
  return iq * a.kt_nm_per_a / a.eta();
}
inline double current_from_reported_torque_a(const Model& m, int joint, double torque_nm) {
  const ActuatorConfig& a = m.config.actuators[joint];
  return torque_nm * a.eta() / a.kt_nm_per_a;
}

/// Drive limits, the same numbers for the optimiser, the simulator and the firmware.
inline double current_limit_a(const Model& m, int joint) { return m.config.actuators[joint].peak_current_a; }
inline double torque_limit_nm(const Model& m, int joint) { return m.config.joints[joint].torque_limit_nm; }
inline double speed_limit_rad_per_s(const Model& m, int joint) { return m.config.joints[joint].velocity_limit_rad_per_s; }
inline double clamp_current(const Model& m, int joint, double iq) {
  const double lim = current_limit_a(m, joint);
  return std::clamp(iq, -lim, lim);
}
inline bool within_position_limits(const Model& m, int joint, double q, double margin_rad = 0.0) {
  const JointConfig& j = m.config.joints[joint];
  return q >= j.position_min_rad + margin_rad && q <= j.position_max_rad - margin_rad;
}

}  // namespace springbok::model
