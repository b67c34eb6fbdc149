#include "springbok/model/leg_config.hpp"

#include <cmath>

namespace springbok::model {

namespace {

// Ceilings of a leg of this class (a few kilograms to tens, segments of decimetres,
// drives of tens of newton-metres; docs/config.md): orders of magnitude above any such
// leg, so that only a typo or a unit slip is refused (a 1e100 m shank gave NaN rows in
// the impact map with exit 0).
constexpr double kMaxGravityMps2 = 30.0;  // Jupiter's 24.8
constexpr double kMaxBodyMassKg = 100.0;
constexpr double kMaxInertiaKgm2 = 10.0;
constexpr double kMaxSegmentLengthM = 2.0;
constexpr double kMaxJointSpeedRadPerS = 500.0;  // the drive ranges' ceiling (firmware.yaml)
constexpr double kMaxJointTorqueNm = 1000.0;     // the drive ranges' ceiling (firmware.yaml)
constexpr double kMaxTorqueConstantNmPerA = 10.0;
constexpr double kMaxGearRatio = 1000.0;
constexpr double kMaxCurrentA = 1000.0;
constexpr double kMaxPackVoltageV = 200.0;  // the bus voltage range's ceiling (firmware.yaml)
constexpr double kMaxCapacityAh = 1000.0;
constexpr double kMaxFrictionCoefficient = 2.0;  // rubber on dry concrete is about 1

BodyConfig read_body(const StrictNode& n) {
  BodyConfig b;
  b.mass_kg = n.number("mass_kg", Bound::kPositive, kMaxBodyMassKg, "kg");
  b.com_m = n.numbers<2>("com_m");
  b.iyy_kgm2 = n.number("iyy_kgm2", Bound::kPositive, kMaxInertiaKgm2, "kg m^2");
  b.ixx_kgm2 = n.number("ixx_kgm2", Bound::kPositive, kMaxInertiaKgm2, "kg m^2");
  b.izz_kgm2 = n.number("izz_kgm2", Bound::kPositive, kMaxInertiaKgm2, "kg m^2");
  // Principal moments of a real body obey the triangle inequality; MuJoCo and every
  // other 3D engine refuse a tensor that breaks it.
  const double x = b.ixx_kgm2, y = b.iyy_kgm2, z = b.izz_kgm2;
  const auto moments = "Ixx " + std::to_string(x) + ", Iyy " + std::to_string(y) + ", Izz " + std::to_string(z);
  const std::string why = "expected principal moments of a physical body (none above the sum of the other two), got " + moments;
  if (x > y + z) n.fail("ixx_kgm2", why);
  if (y > x + z) n.fail("iyy_kgm2", why);
  if (z > x + y) n.fail("izz_kgm2", why);
  return b;
}

JointConfig read_joint(const StrictNode& n) {
  JointConfig j;
  j.axis_sign = n.integer("axis_sign", -1, 1);
  if (j.axis_sign == 0) n.fail("axis_sign", "expected +1 or -1, got 0");
  const auto lim = n.interval("position_limits_rad");
  j.position_min_rad = lim[0];
  j.position_max_rad = lim[1];
  j.velocity_limit_rad_per_s =
      n.number("velocity_limit_rad_per_s", Bound::kPositive, kMaxJointSpeedRadPerS, "rad/s");
  j.torque_limit_nm = n.number("torque_limit_nm", Bound::kPositive, kMaxJointTorqueNm, "Nm");
  return j;
}

ActuatorConfig read_actuator(const StrictNode& n) {
  ActuatorConfig a;
  a.kt_nm_per_a = n.number("kt_nm_per_a", Bound::kPositive, kMaxTorqueConstantNmPerA, "Nm/A");
  a.gear_ratio = n.number("gear_ratio", Bound::kPositive, kMaxGearRatio, "");
  a.rotor_inertia_kgm2 = n.number("rotor_inertia_kgm2", Bound::kNonNegative);
  a.phase_resistance_ohm = n.number("phase_resistance_ohm", Bound::kNonNegative);
  a.phase_inductance_h = n.number("phase_inductance_h", Bound::kNonNegative);
  a.q_axis_inductance_h = n.number("q_axis_inductance_h", Bound::kNonNegative);
  a.peak_current_a = n.number("peak_current_a", Bound::kPositive, kMaxCurrentA, "A");
  a.continuous_current_a = n.number("continuous_current_a", Bound::kPositive);
  if (a.continuous_current_a > a.peak_current_a)
    n.fail("continuous_current_a", "expected at most peak_current_a (" + std::to_string(a.peak_current_a) + ")");
  a.static_friction_nm = n.number("static_friction_nm", Bound::kNonNegative);
  a.viscous_friction_nm_s_per_rad = n.number("viscous_friction_nm_s_per_rad", Bound::kNonNegative);
  a.sign_smoothing_s_per_rad = n.number("sign_smoothing_s_per_rad", Bound::kPositive);
  return a;
}

}  // namespace

LegConfig read_leg_config(const StrictNode& root) {
  LegConfig c;
  c.gravity_mps2 = root.number("gravity_mps2", Bound::kPositive, kMaxGravityMps2, "m/s^2");
  const StrictNode bodies = root.child("bodies");
  c.base = read_body(bodies.child("base"));
  c.femur = read_body(bodies.child("femur"));
  c.shin = read_body(bodies.child("shin"));
  const StrictNode seg = root.child("segments");
  c.thigh_length_m = seg.number("thigh_length_m", Bound::kPositive, kMaxSegmentLengthM, "m");
  c.shank_length_m = seg.number("shank_length_m", Bound::kPositive, kMaxSegmentLengthM, "m");
  const StrictNode joints = root.child("joints");
  c.joints[0] = read_joint(joints.child("hip"));
  c.joints[1] = read_joint(joints.child("knee"));
  const StrictNode act = root.child("actuators");
  c.actuators[0] = read_actuator(act.child("hip"));
  c.actuators[1] = read_actuator(act.child("knee"));
  const StrictNode bat = root.child("battery");
  c.battery.nominal_voltage_v =
      bat.number("nominal_voltage_v", Bound::kPositive, kMaxPackVoltageV, "V");
  c.battery.internal_resistance_ohm = bat.number("internal_resistance_ohm", Bound::kNonNegative);
  c.battery.capacity_ah = bat.number("capacity_ah", Bound::kPositive, kMaxCapacityAh, "Ah");
  c.battery.peak_discharge_current_a =
      bat.number("peak_discharge_current_a", Bound::kPositive, kMaxCurrentA, "A");
  c.friction_coefficient = root.child("contact").number("friction_coefficient", Bound::kNonNegative,
                                                        kMaxFrictionCoefficient, "");
  return c;
}

LegConfig load_leg_config(const std::string& path) {
  LegConfig c = read_strict(StrictDocument::from_file(path), read_leg_config);
  c.source = path;
  return c;
}

LegConfig parse_leg_config(const std::string& yaml_text, const std::string& name) {
  LegConfig c = read_strict(StrictDocument::from_string(yaml_text, name), read_leg_config);
  c.source = name;
  return c;
}

}  // namespace springbok::model

#include "springbok/model/config_hash.hpp"

namespace springbok::model {

std::uint64_t leg_config_hash(const LegConfig& c) {
  Fingerprint f;
  f.add(c.gravity_mps2);
  for (const BodyConfig* b : {&c.base, &c.femur, &c.shin})
    f.add(b->mass_kg).add(b->com_m[0]).add(b->com_m[1]).add(b->iyy_kgm2).add(b->ixx_kgm2).add(b->izz_kgm2);
  f.add(c.thigh_length_m).add(c.shank_length_m);
  for (const JointConfig& j : c.joints)
    f.add(j.axis_sign).add(j.position_min_rad).add(j.position_max_rad).add(j.velocity_limit_rad_per_s).add(j.torque_limit_nm);
  for (const ActuatorConfig& a : c.actuators)
    f.add(a.kt_nm_per_a).add(a.gear_ratio).add(a.rotor_inertia_kgm2).add(a.phase_resistance_ohm).add(a.phase_inductance_h)
        .add(a.q_axis_inductance_h).add(a.peak_current_a).add(a.continuous_current_a).add(a.static_friction_nm)
        .add(a.viscous_friction_nm_s_per_rad).add(a.sign_smoothing_s_per_rad);
  f.add(c.battery.nominal_voltage_v).add(c.battery.internal_resistance_ohm).add(c.battery.capacity_ah)
      .add(c.battery.peak_discharge_current_a);
  f.add(c.friction_coefficient);
  return f.value();
}

}  // namespace springbok::model
