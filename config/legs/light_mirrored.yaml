# A lighter, shorter leg than awesome_leg, for checking that every tool carries over
# to another leg: other masses and link lengths, 36:1 drives with lower current and
# higher speed limits, and both joint axes of the other sign (a mirrored leg).
# Same schema and conventions as config/awesome_leg.yaml (docs/config.md).

gravity_mps2: 9.81

bodies:
  base:
    mass_kg: 5.2
    com_m: [0.0, 0.04]
    iyy_kgm2: 0.018
    ixx_kgm2: 0.028
    izz_kgm2: 0.019
  femur:
    mass_kg: 2.1
    com_m: [0.0, -0.12]
    iyy_kgm2: 0.016
    ixx_kgm2: 0.017
    izz_kgm2: 0.0020
  shin:
    mass_kg: 0.8
    com_m: [0.0, -0.14]
    iyy_kgm2: 0.011
    ixx_kgm2: 0.011
    izz_kgm2: 0.0006

segments:
  thigh_length_m: 0.250
  shank_length_m: 0.330

joints:
  hip:
    axis_sign: -1             # the other sign from awesome_leg's hip
    position_limits_rad: [-2.3, 2.3]
    velocity_limit_rad_per_s: 28.0
    torque_limit_nm: 70.0
  knee:
    axis_sign: 1              # the other sign from awesome_leg's knee
    position_limits_rad: [-2.3, 2.3]
    velocity_limit_rad_per_s: 28.0
    torque_limit_nm: 70.0

actuators:
  hip:
    kt_nm_per_a: 0.055
    gear_ratio: 36.0
    rotor_inertia_kgm2: 5.0e-5
    phase_resistance_ohm: 0.11
    phase_inductance_h: 1.2e-4
    q_axis_inductance_h: 1.8e-4
    peak_current_a: 36.0
    continuous_current_a: 16.0
    static_friction_nm: 1.8
    viscous_friction_nm_s_per_rad: 0.8
    sign_smoothing_s_per_rad: 20.0
  knee:
    kt_nm_per_a: 0.055
    gear_ratio: 36.0
    rotor_inertia_kgm2: 5.0e-5
    phase_resistance_ohm: 0.11
    phase_inductance_h: 1.2e-4
    q_axis_inductance_h: 1.8e-4
    peak_current_a: 36.0
    continuous_current_a: 16.0
    static_friction_nm: 3.5
    viscous_friction_nm_s_per_rad: 1.0
    sign_smoothing_s_per_rad: 20.0

battery:
  nominal_voltage_v: 44.4     # 12 Li-ion cells
  internal_resistance_ohm: 0.06
  capacity_ah: 10.0
  peak_discharge_current_a: 60.0

contact:
  friction_coefficient: 0.6
