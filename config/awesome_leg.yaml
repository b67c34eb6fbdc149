# The 2-DOF leg of Patrizi et al. ("Optimal Design of Agile Jumping Maneuvers for
# a Single Leg System") on its vertical sliding guide. Numbers from the authors'
# URDF and calibration (see ../shared/reference/awesome_leg.md).
# SI units throughout, radians; every key names its unit.
# Planar model in the x-z plane: q = [z_base, q_hip, q_knee]; all joint axes are
# parallel to y. Points are in-plane (x, z) in the body's own frame.

gravity_mps2: 9.81

bodies:
  base:                       # moves on the guide; hip joint at its frame origin
    mass_kg: 7.3800519
    com_m: [-6.05e-6, 0.06051]
    iyy_kgm2: 0.026978        # about the joint axis: the only one the planar model uses
    ixx_kgm2: 0.044625        # Ixx, Izz: only for 3D engines (the MuJoCo cross-check)
    izz_kgm2: 0.027957
  femur:
    mass_kg: 3.3712777
    com_m: [-1.78e-5, -0.222821]
    iyy_kgm2: 0.043720
    # The URDF's full femur tensor is not positive definite; these two are a valid
    # choice for 3D engines and do not enter the planar dynamics.
    ixx_kgm2: 0.046647
    izz_kgm2: 0.0040
  shin:
    mass_kg: 1.3106594
    com_m: [9.2e-7, -0.187301]
    iyy_kgm2: 0.040269
    ixx_kgm2: 0.040134
    izz_kgm2: 0.0015274

segments:
  thigh_length_m: 0.300       # hip to knee, along the femur's -z axis
  shank_length_m: 0.451       # knee to tip (the point contact), along the shin's -z axis

joints:
  hip:
    axis_sign: 1              # +1: rotation about +y; the URDF's knee axis is -y
    position_limits_rad: [-2.4, 2.4]
    velocity_limit_rad_per_s: 20.0
    torque_limit_nm: 112.0
  knee:
    axis_sign: -1
    position_limits_rad: [-2.4, 2.4]
    velocity_limit_rad_per_s: 20.0
    torque_limit_nm: 112.0

actuators:
  hip:
    kt_nm_per_a: 0.045                  # motor-side torque constant
    gear_ratio: 50.0                    # motor turns per link turn (eta = 1/50)
    rotor_inertia_kgm2: 6.6e-5          # motor side; 0.165 kg m^2 reflected at the link
    phase_resistance_ohm: 0.09          # the optimisation's value
    phase_inductance_h: 1.04e-4
    q_axis_inductance_h: 1.56e-4        # L_q = 1.5 L_m
    peak_current_a: 50.0
    continuous_current_a: 24.0
    static_friction_nm: 3.24            # link side, K_fs
    viscous_friction_nm_s_per_rad: 1.45 # link side, K_fd
    sign_smoothing_s_per_rad: 20.0      # signh(v) = tanh(k v)
  knee:
    kt_nm_per_a: 0.045
    gear_ratio: 50.0
    rotor_inertia_kgm2: 6.6e-5
    phase_resistance_ohm: 0.09
    phase_inductance_h: 1.04e-4
    q_axis_inductance_h: 1.56e-4
    peak_current_a: 50.0
    continuous_current_a: 24.0
    static_friction_nm: 10.72
    viscous_friction_nm_s_per_rad: 1.77
    sign_smoothing_s_per_rad: 20.0

battery:
  nominal_voltage_v: 51.2
  # Not published for the leg's pack: 40 mOhm is typical of a 16-cell 25 Ah LiFePO4
  # pack with its wiring; it only shapes the bus voltage, never the regenerated energy.
  internal_resistance_ohm: 0.04
  capacity_ah: 25.0
  peak_discharge_current_a: 100.0

contact:
  friction_coefficient: 0.6
