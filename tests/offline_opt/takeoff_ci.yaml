# A small instance of config/takeoff.yaml for the tests (tests/offline_opt/takeoff_family_test.cpp):
# 20 + 14 coarse intervals and a 5 ms refined grid, so that a whole table is built in seconds.

grid:
  stance_intervals: 20
  flight_intervals: 14
  time_step_bounds_s: [0.002, 0.03]
  refined_time_step_s: 0.005

limits:
  position_margin_rad: 0.04     # joint positions within the limits minus this
  speed_limit_rad_per_s: 19.285 # 0.95 x 20.3 rad/s
  min_joint_height_m: 0.02      # hip and knee stay this far above the ground
  apex_min_extension: 0.9       # (hip height - tip height) at the apex / full leg length
  # The stance normal force (f_z, and f_z plus and minus the tracking ripple below) stays
  # above this: with f_z >= 0 only, the optimum lets the body nearly fall free at the
  # bottom of its counter-movement (f_z ~0.3 N) and any unmodelled horizontal force
  # then slides the foot. About a quarter of the weight (118 N).
  min_normal_force_n: 30.0
  # The cone the plan keeps, below the leg's 0.6 (awesome_leg.yaml), as the landing
  # does: room for what the ripple model leaves out (drive current steps, sensor noise
  # in the impedance). Measured cost of each margin: docs/takeoff.md.
  design_friction_coefficient: 0.5
  # Current and torque limits: from the leg config.

stance:
  tip_x_from_hip_m: 0.0         # as config/takeoff.yaml

# How the table is played (leg_sim replay, the executive): joint impedance around the
# 1 kHz set-point the drive holds for a tick, plus the drive's torque command. The held
# set-point makes the impedance torque a sawtooth of +-(Kp v + Kd a) T / 2 per joint
# (at 7 rad/s: +-10 Nm); with the foot stuck the ground takes it, and the plan keeps the
# friction cone and the normal-force margin for its force plus and minus that ripple.
tracking:
  kp_nm_per_rad: [3000.0, 3000.0]   # the paper's gains
  kd_nm_s_per_rad: [20.0, 20.0]
  command_period_s: 0.001

# Quadratic regularisations, integrated over time (weight x integral of |.|^2 dt).
# They keep the solution executable (paper Fig. 4: without yank and jerk costs the
# inverse-dynamics transcription hides a force impulse between the nodes). Each is
# sized to cost well under 1 mm of apex height at the optimum.
weights:
  force: 1.0e-8           # per (N)^2 s
  yank: 1.0e-10           # per (N/s)^2 s
  velocity: 1.0e-6        # per (rad/s)^2 s
  acceleration: 1.0e-6    # per (rad/s^2)^2 s; the shipped value (config/takeoff.yaml says why)
  jerk: 1.0e-10           # per (rad/s^3)^2 s

initial_guess:
  pose_rad: [0.6, 1.2]          # crouched start; the optimiser chooses the real one
  time_step_s: 0.005

solver:
  tolerance: 1.0e-6
  max_iterations: 1500
