# Landing optimisation (paper Sec. III-D-F, problem 40): the landing configuration and
# joint impedance that regenerate the most energy while the leg brakes
# (docs/landing.md). Read with the strict loader; SI units, radians.

horizon:
  intervals: 120            # RK4 shooting intervals of the closed-loop stance dynamics
  duration_s: 0.6           # fixed braking window from touchdown (the leg must be at rest by then)

limits:
  # Design margins so that the landing also holds at +-10 % impact velocity
  # (robustness below; what they cost: docs/landing.md).
  design_friction_coefficient: 0.45   # the leg's is 0.6 (awesome_leg.yaml)
  position_margin_rad: 0.15           # from the end stops (+-2.4 rad)
  min_joint_height_m: 0.08            # hip and knee above the ground
  design_current_fraction: 0.9        # of each joint's own drive peak (awesome_leg: 45 of 50 A)
  rest_velocity_si: 0.02              # |v| at the last node [m/s, rad/s]
  # The knee bent the take-off's way (its tables start at q_knee ~ +2.1 rad), so that
  # Recover never passes the loaded leg through straight; the other way's optimum is
  # its mirror image, 0.0005 J better at 2.7 m/s (docs/landing.md).
  knee_bend: positive                 # positive | negative | either
  kp_bounds_nm_per_rad: [0.0, 4000.0]
  kd_bounds_nm_s_per_rad: [0.0, 100.0]

# The foot placement (one stance tip x for every stance). After a
# landing the foot stays where it touched down (rigid stance, no slip by design) and the
# hip moves vertically only, so Recover reaches the thrust table's start pose only if the
# landing touches down at the start pose's tip x. An equality at touchdown (node 0; the
# tip is then held through braking); the take-off holds its stance at the same x
# (config/takeoff.yaml, stance.tip_x_from_hip_m), and trajectories::check_stance_placement
# refuses a thrust and a landing table whose tip x differ by more than its tolerance.
stance:
  tip_x_from_hip_m: 0.0         # tip x minus hip x at touchdown [m]: directly below the hip

cost:
  # J: - regen + impact_loss * E_lost + kp * |Kp|^2 + kd * |Kd|^2 + terminal_velocity * |v_N|^2
  positive_part_smoothing_w: 1.0      # max(P, 0) ~ (P + sqrt(P^2 + eps^2)) / 2, eps in W
  impact_loss: 0.2                    # per J lost at the impact (the paper's impact cost)
  kp: 1.0e-6                          # per (Nm/rad)^2: keeps the gains identifiable where regen is flat (slow impacts)
  kd: 1.0e-5                          # per (Nm s/rad)^2
  terminal_velocity: 1.0              # per (m/s)^2 at the last node (paper's l_v,f)

# Multiple starts within the knee-bend direction above: crouched and deep. (Shin-
# vertical [0.6, 0.6] / Kp 150 / Kd 8 reached crouched_soft's optimum at 2.7 m/s.)
starts:
  crouched_soft:   {q_landing_rad: [1.0, 1.0], kp_nm_per_rad: [60.0, 60.0], kd_nm_s_per_rad: [5.0, 5.0]}
  deep:            {q_landing_rad: [1.3, 1.3], kp_nm_per_rad: [40.0, 40.0], kd_nm_s_per_rad: [4.0, 4.0]}

table:
  impact_velocity_range_mps: [0.5, 3.5]
  impact_velocity_step_mps: 0.25

robustness:
  impact_velocity_fraction: 0.1       # the landing is checked at (1 +- this) x the design velocity

solver:
  tolerance: 1.0e-6
  max_iterations: 500

# The fixed hand-chosen landing every comparison uses (issue 6): do not tune.
baseline:
  q_landing_rad: [0.6, 0.6]
  kp_nm_per_rad: [300.0, 300.0]
  kd_nm_s_per_rad: [10.0, 10.0]
