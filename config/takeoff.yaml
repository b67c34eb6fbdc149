# Take-off trajectory optimisation (paper Sec. III-C, problem 21): the highest jump
# within the drive limits. Read with the strict loader; SI units, radians.

grid:
  stance_intervals: 60          # the paper: contact on the first 60 of 100 nodes
  flight_intervals: 40
  time_step_bounds_s: [0.001, 0.01]   # each phase's step is a free parameter
  refined_time_step_s: 0.001    # the 1 kHz re-solve

limits:
  position_margin_rad: 0.04     # joint positions within the limits minus this
  # 0.95 x 20.3 rad/s: the paper's planning limit, which issue 5 asks for. It stays 3.6 %
  # below the leg config's 20 rad/s rating (awesome_leg.yaml velocity_limit_rad_per_s,
  # which ThrustTable.ShippedTablesStayWithinTheDriveLimits checks on every sample);
  # 0.95 x 20 = 19.0 would be the margin taken from our own rating instead.
  speed_limit_rad_per_s: 19.285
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

# The foot placement (one stance tip x for every stance). On the
# guide the hip moves vertically only, so with the tip stuck the stance has one free
# coordinate and Recover reaches this table's start pose only if the landing put the tip
# where the take-off holds it. The take-off holds the tip here (an equality on the start
# pose; the tip is still through the stance), the landing touches down at the same x
# (config/landing.yaml, stance.tip_x_from_hip_m), and the load-time pairing check
# trajectories::check_stance_placement refuses a thrust and a landing table whose tip x
# differ by more than its tolerance (it reads the thrust table's first sample, the start
# pose, through model/'s kinematics).
stance:
  tip_x_from_hip_m: 0.0         # tip x minus hip x [m]: directly below the hip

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
  # Acceleration: 1e-6, not less. With 1e-9 (~1e-8 per solver unit^2
  # over a 1 ms step) the joint accelerations had almost no curvature: our SQP's QP steps
  # on the refined 1 ms problem reshaped the start crouch (0.4 rad) and the flight swing
  # at the full step and broke the guide rows, so it stalled (docs/takeoff.md). At 1e-6
  # both solves converge on our SQP (coarse 83 + refined 7 iterations, was 106 + stall)
  # and the apex costs 0.19 mm (0.50274 m vs 0.50293 m refined by Ipopt with 1e-9).
  acceleration: 1.0e-6    # per (rad/s^2)^2 s
  jerk: 1.0e-10           # per (rad/s^3)^2 s

initial_guess:
  # Crouched start; the optimiser chooses the real one (with the tip at the stance tip x
  # above). From this crouch, with the acceleration weight above, our SQP finds a 0.474 s
  # stance (807 nodes at 1 kHz) in 83 + 7 iterations (coarse + refined, both ours); the
  # stance duration is a flat direction of the apex, so the node count follows the local
  # optimum (593-839 nodes at neighbouring weights; a 9 ms guess step fails: docs/takeoff.md).
  pose_rad: [1.0, 1.8]
  time_step_s: 0.005

solver:
  tolerance: 1.0e-6
  max_iterations: 1500
