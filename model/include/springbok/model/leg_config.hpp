#pragma once
// The leg's parameters as read from config/awesome_leg.yaml (schema: docs/config.md).
#include <array>
#include <string>

#include "springbok/model/strict_yaml.hpp"

namespace springbok::model {

inline constexpr int kNumActuated = 2;  ///< hip, knee
inline constexpr int kNv = 3;           ///< [z_base, q_hip, q_knee]

struct BodyConfig {
  double mass_kg = 0;
  std::array<double, 2> com_m{};  ///< in-plane (x, z) in the body frame
  double iyy_kgm2 = 0;            ///< about the joint axis, at the CoM
  double ixx_kgm2 = 0;            ///< 3D engines only
  double izz_kgm2 = 0;            ///< 3D engines only
};

struct JointConfig {
  int axis_sign = 1;  ///< +1: rotation about +y
  double position_min_rad = 0;
  double position_max_rad = 0;
  double velocity_limit_rad_per_s = 0;
  double torque_limit_nm = 0;
};

struct ActuatorConfig {
  double kt_nm_per_a = 0;           ///< motor side
  double gear_ratio = 0;            ///< motor turns per link turn; eta = 1 / gear_ratio
  double rotor_inertia_kgm2 = 0;    ///< motor side
  double phase_resistance_ohm = 0;
  double phase_inductance_h = 0;
  double q_axis_inductance_h = 0;
  double peak_current_a = 0;
  double continuous_current_a = 0;
  double static_friction_nm = 0;    ///< link side, K_fs
  double viscous_friction_nm_s_per_rad = 0;  ///< link side, K_fd
  double sign_smoothing_s_per_rad = 0;       ///< k in tanh(k v)
  double eta() const { return 1.0 / gear_ratio; }
};

struct BatteryConfig {
  double nominal_voltage_v = 0;
  double internal_resistance_ohm = 0;
  double capacity_ah = 0;
  double peak_discharge_current_a = 0;
};

struct LegConfig {
  std::string source;  ///< the file it was read from
  double gravity_mps2 = 0;
  BodyConfig base, femur, shin;
  double thigh_length_m = 0;
  double shank_length_m = 0;
  std::array<JointConfig, kNumActuated> joints{};        ///< hip, knee
  std::array<ActuatorConfig, kNumActuated> actuators{};  ///< hip, knee
  BatteryConfig battery;
  double friction_coefficient = 0;
};

/// Reads and validates a leg config; throws ConfigError naming file, line, key.
LegConfig load_leg_config(const std::string& path);
/// Same from YAML text; `name` is used in messages in place of a file name.
LegConfig parse_leg_config(const std::string& yaml_text, const std::string& name);
/// The reader itself, for configs that embed a leg section.
LegConfig read_leg_config(const StrictNode& root);

}  // namespace springbok::model
