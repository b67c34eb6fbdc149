# A heavier leg than awesome_leg, for checking that every tool carries over to
# another leg: other masses and link lengths, 40:1 drives, a weaker knee drive
# (40 A against the hip's 60 A) and the knee axis of the other sign.
# Same schema and conventions as config/awesome_leg.yaml (docs/config.md).

gravity_mps2: 9.81

bodies:
  base:
    mass_kg: 8.6
    com_m: [0.0, 0.05]
    iyy_kgm2: 0.032
    ixx_kgm2: 0.050
    izz_kgm2: 0.034
  femur:
    mass_kg: 2.9
    com_m: [0.0, -0.16]
    iyy_kgm2: 0.036
    ixx_kgm2: 0.038
    izz_kgm2: 0.0035
  shin:
    mass_kg: 1.1
    com_m: [0.0, -0.17]
    iyy_kgm2: 0.021
    ixx_kgm2: 0.021
    izz_kgm2: 0.0010

segments:
  thigh_length_m: 0.330
  shank_length_m: 0.400

joints:
  hip:
    axis_sign: 1
    position_limits_rad: [-2.5, 2.5]
    velocity_limit_rad_per_s: 24.0
    torque_limit_nm: 120.0
  knee:
    axis_sign: 1              # the other sign from awesome_leg's knee
    position_limits_rad: [-2.5, 2.5]
    velocity_limit_rad_per_s: 24.0
    torque_limit_nm: 80.0

actuators:
  hip:
    kt_nm_per_a: 0.050
    gear_ratio: 40.0
    rotor_inertia_kgm2: 8.0e-5
    phase_resistance_ohm: 0.08
    phase_inductance_h: 1.0e-4
    q_axis_inductance_h: 1.5e-4
    peak_current_a: 60.0
    continuous_current_a: 28.0
    static_friction_nm: 2.6
    viscous_friction_nm_s_per_rad: 1.1
    sign_smoothing_s_per_rad: 20.0
  knee:
    kt_nm_per_a: 0.050
    gear_ratio: 40.0
    rotor_inertia_kgm2: 8.0e-5
    phase_resistance_ohm: 0.08
    phase_inductance_h: 1.0e-4
    q_axis_inductance_h: 1.5e-4
    peak_current_a: 40.0
    continuous_current_a: 20.0
    static_friction_nm: 6.0
    viscous_friction_nm_s_per_rad: 1.3
    sign_smoothing_s_per_rad: 20.0

battery:
  nominal_voltage_v: 48.1     # 13 Li-ion cells
  internal_resistance_ohm: 0.05
  capacity_ah: 20.0
  peak_discharge_current_a: 90.0

contact:
  friction_coefficient: 0.7
