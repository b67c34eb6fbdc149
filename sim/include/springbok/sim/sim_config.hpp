#pragma once
// The simulator's own settings (config/sim.yaml): integrator tolerances, control
// rate, contact model, sensors, guide, settling test. Strict like every Springbok
// config: unknown keys and out-of-range values are refused with file:line:key.
#include <cstdint>
#include <string>

#include "springbok/model/strict_yaml.hpp"

namespace springbok::sim {

enum class ContactModel { kRigid, kCompliant };
/// Which of model/'s impact maps the rigid contact applies at touchdown.
enum class ImpactMap { kCoulomb, kSticking, kVerticalImpulse };
/// Nonlinear solver of the Adams method (rigid phases). Newton with a dense
/// difference-quotient Jacobian copes with the stiff tanh friction near zero speed.
enum class AdamsSolver { kNewton, kFixedPoint };
/// The time stepper (docs/sim.md, "State and integrator"). CVODE's multistep Adams
/// restarts at order 1 after every command change (1 kHz in the loop); the explicit
/// Runge-Kutta schemes restart for the price of one right-hand side.
enum class IntegratorMethod {
  kCvode,      ///< CVODE Adams-Moulton (rigid) / BDF (compliant): the reference
  kArkodeErk,  ///< ARKODE ERKStep with `erk_table`, its root finding on the dense output
};

struct IntegratorConfig {
  IntegratorMethod method = IntegratorMethod::kCvode;
  /// ARKODE's name of the embedded explicit table (ARKodeButcherTable_LoadERKByName).
  std::string erk_table = "ARKODE_VERNER_8_5_6";
  double relative_tolerance = 1e-10;
  double absolute_tolerance_si = 1e-12;      ///< on q [m, rad] and v [m/s, rad/s]
  double energy_absolute_tolerance_j = 1e-9;  ///< on the energy quadrature states
  int adams_max_order = 12;
  int bdf_max_order = 5;
  AdamsSolver adams_solver = AdamsSolver::kNewton;
  long max_steps_per_tick = 200000;
};

struct CompliantContactConfig {
  double stiffness_n_per_m = 1e5;
  /// Normal damping c = 2 zeta sqrt(k M_total); zeta >= 1 makes the impact plastic.
  double damping_ratio = 1.0;
  /// Regularised Coulomb friction f_t = -mu f_n tanh(v_t / v_reg).
  double friction_regularisation_velocity_mps = 1e-3;
};

struct ContactConfig {
  ContactModel model = ContactModel::kRigid;
  ImpactMap impact_map = ImpactMap::kCoulomb;
  CompliantContactConfig compliant;
  /// Stance holds the tip on acceleration level; at a control tick the state is
  /// projected back onto the position and velocity constraints when the drift
  /// exceeds these.
  double projection_position_tolerance_m = 1e-9;
  double projection_velocity_tolerance_mps = 1e-9;
};

struct SensorConfig {
  std::uint64_t seed = 1;
  double encoder_resolution_rad = 0;        ///< 0: no quantisation
  double position_noise_std_rad = 0;
  double velocity_filter_cutoff_hz = 200;   ///< first-order low-pass on the finite difference
  double velocity_noise_std_rad_per_s = 0;
  double current_resolution_a = 0;
  double current_noise_std_a = 0;
  /// Probability that a joint's drive reply is missed at a tick (the bus lost it):
  /// the reading then holds that joint's previous values and is marked not fresh.
  /// Drawn from its own stream (seeded from `seed`), so the noise stream is the same
  /// whatever this is.
  double missed_reply_probability = 0;
};

struct SimConfig {
  std::string source;
  IntegratorConfig integrator;
  double control_rate_hz = 1000;
  ContactConfig contact;
  SensorConfig sensors;
  /// Height of the ground the tip lands on [m]. The controller assumes 0; a nonzero
  /// value is a floor higher (> 0) or lower than assumed (the campaign's +-2 cm).
  double ground_height_m = 0;
  /// The guide's lower end stop, as the height of the hip (base origin) [m].
  double guide_lower_end_hip_height_m = 0.05;
  /// Settled: every |v| below this (m/s and rad/s) for settle_duration_s in stance.
  double settle_velocity_threshold_si = 1e-3;
  double settle_duration_s = 0.05;
  int max_events = 10000;
};

SimConfig load_sim_config(const std::string& path);
SimConfig parse_sim_config(const std::string& yaml_text, const std::string& name);
SimConfig read_sim_config(const model::StrictNode& root);

const char* to_string(ContactModel m);
const char* to_string(ImpactMap m);

}  // namespace springbok::sim
