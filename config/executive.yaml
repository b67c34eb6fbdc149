# The jump executive (fsm/, docs/executive.md): phase timings, impedances, safety
# limits and estimator settings. Read strictly (unknown keys refused). SI units, radians.
# The leg is config/awesome_leg.yaml; the thrust and landing tables are compiled in
# trajectories/generated/.

tick_s: 0.001                    # the 1 kHz loop; a missed reply is extrapolated by this

passive:
  damping_nm_s_per_rad: [1.0, 1.0]   # at start and after a reset: nothing moves
fault:
  # Latched safe state: pure damping. 5 Nm s/rad stops the 0.17 kg m^2 reflected rotor
  # inertia in ~35 ms without a current spike (5 Nm s/rad x 20 rad/s = 100 Nm < 112 Nm).
  damping_nm_s_per_rad: [5.0, 5.0]

settle:                          # minimum-jerk move to the thrust table's start pose
  duration_s: 1.5
  hold_s: 0.3
  # Also the Stance and Recover impedance (with the static stance torque as feed-forward;
  # the foot placement's hop uses the thrust's gains):
  # 300 Nm/rad leaves ~1 mm tip error against a 3 Nm torque error.
  kp_nm_per_rad: [300.0, 300.0]
  kd_nm_s_per_rad: [8.0, 8.0]

stance:
  mode: on_request               # on_request (Request::kJump) | cyclic (after dwell_s)
  dwell_s: 0.5

thrust:
  # The simulator's table replay uses these: stiff tracking of a plan that already
  # carries the torque (the feed-forward does the work, the gains catch the errors).
  kp_nm_per_rad: [3000.0, 3000.0]
  kd_nm_s_per_rad: [20.0, 20.0]
  feedforward: plan_current      # plan_current (Kt i_q / eta of the plan) | plan_link_torque
  # Lift-off accepted from this long before the plan's lift-off sample on (no false
  # release in the counter-movement); a fault if none by the table's last (apex) sample.
  liftoff_window_s: 0.04
  # The stance holds the start pose only as well as the stuck foot allows (a landing
  # elsewhere leaves 0.03-0.15 rad): that error is added to the plan's set point at the
  # start and faded out by a minimum-jerk over this time, instead of a 100 Nm step at
  # 3000 Nm/rad on the first tick (the counter-movement's first ~0.1 s).
  start_blend_s: 0.1
  # The rated speed (the leg config's velocity limit) is not to be exceeded: a plan at up
  # to 0.96 of it is tracked with ~1 rad/s of overshoot after the lift-off, and a leg that
  # lags it (heavier, more friction, current clamped) catches up at up to 22 rad/s pulled
  # by the position gain. Above this fraction of the rating, the feed-forward and the
  # set point's lead that push a joint faster taper linearly to zero at the rating (the
  # jump is degraded a little, the joint stays within its rating).
  speed_guard_fraction: 0.9
  # The stance check. Before the lift-off window the plan assumes the foot loaded and
  # still (config/takeoff.yaml keeps f_z >= min_normal_force_n = 30 N). The observer's
  # ground force averaged over the window below stance_min_force_n aborts the thrust into
  # the landing impedance where the leg is (then Recover; Fault(stance_lost) if the force
  # is not back when that braking could end). Measured (docs/executive.md): the observer's
  # per-tick error in the thrust's stance is up to -46 N (sigma 14 N) with the campaign's
  # doubled noise and model errors, its 10 ms mean's sigma ~4.5 N; the lowest 10 ms mean
  # of a loaded stance was 22.9 N (a foot sliding on 0-2 N, run 57), of a foot off the
  # ground -340 N. 10 N lies 4.4 sigma under the plan's 30 N margin, 2.9 sigma under
  # the lowest loaded mean measured (22.9 N), and far above a lost foot.
  stance_check_window_s: 0.01
  stance_min_force_n: 10.0
  # A stance the landing left elsewhere (the baseline landing's foot at -0.17 m) is not
  # the plan's. Settle and Recover hop the foot across first (foot_placement, below); if
  # that timed out, the thrust's start blend lifts the foot across to the plan's pose
  # (true force 0 for ~0.1 s, the estimate -300 N), it lands back ~0.125 s in (an impact
  # spike of -600 N in the estimate) and the jump goes on (within 1.8 % of its apex; from
  # some start poses the foot lifts again and the thrust aborts). From a foot
  # not placed (further than foot_placement.tolerance_m from the plan's start, or its
  # placement timed out) the check is armed only from replaced_from_s after the thrust's
  # start (measured: the 10 ms mean is back above 380 N by 0.15 s); from the plan's foot
  # it is armed from the start.
  stance_check_replaced_from_s: 0.15
  # Aborts in a row (no lift-off between them) that latch Fault(stance_lost): one abort is
  # a stance the leg recovers from (campaign run 107), three in a row a leg that cannot
  # stand its plan.
  max_consecutive_aborts: 3

flight:
  # The earliest plausible touchdown: the ballistic prediction minus this. A ground 2 cm
  # higher than assumed comes 7 ms earlier at 2.7 m/s; the lift-off velocity error of
  # ~0.05 m/s moves it by ~5 ms more.
  touchdown_window_s: 0.04
  touchdown_tip_height_m: 0.08   # the estimated tip must be this low for a touchdown
  ramp_margin_s: 0.02            # the landing ramp ends this long before the earliest touchdown
  min_ramp_s: 0.05               # shortest ramp (a low jump)
  # The ramp is tracked with the thrust's stiff gains, so it must ask no more than the
  # drives give: 112 Nm on the hip's ~0.4 kg m^2 in flight (the leg about the hip plus
  # the reflected rotor) is ~280 rad/s^2; half of it leaves the current clamp alone.
  ramp_max_acceleration_rad_per_s2: 140.0
  touchdown_timeout_s: 0.15      # fault if none this long after the predicted touchdown
  impact_velocity_clamp_mps: 0.3 # predictions this far beyond the landing table are clamped

braking:
  rest_speed_rad_per_s: 0.05     # at rest: both joints below this...
  rest_hold_s: 0.1               # ...for this long
  min_duration_s: 0.3
  max_duration_s: 1.5            # then Recover anyway
  # Soft end stops in Touchdown/Braking: the landing tables fold the knee to ~2.2 of its
  # 2.4 rad; a leg 10 % heavier, or landing 2 cm early, reaches the stop at ~2.5 rad/s.
  # Inside the zone a joint moving outward gets -kp x depth - kd x speed (feed-forward,
  # within the torque limit): ~0.5 J of the knee's ~1-2 J there taken in the first 0.1 rad.
  soft_stop_zone_rad: 0.3
  soft_stop_kp_nm_per_rad: [400.0, 400.0]
  soft_stop_kd_nm_s_per_rad: [15.0, 15.0]

recover:
  duration_s: 1.0                # at least; longer if the motion would unload the foot (next)
  hold_s: 0.2
  # The minimum-jerk move may accelerate the CoM down by at most this fraction of g (the
  # ground then still carries that much less than the weight). A landing folded the
  # other way recovers through the straight leg, where the CoM's deceleration grows with
  # the joint speed squared: in 1 s that lifted the foot off (base rising at 1.5 m/s).
  max_unloading: 0.5

# The controlled stop: a Stop request is honoured in Settle or Stance (a jump in progress
# lands, brakes and recovers first). Damped at the stance's crouch the leg would fold:
# the knee holds ~32 Nm of the weight there and folds onto its end stop at ~4 rad/s. So
# the leg stands up along the line of poses that keep the stuck foot where it is, to the
# most bent pose whose stance hold torques are within max_friction_fraction of each
# joint's static friction (this leg: knee ~0.2 rad, 1.2 / 4.1 Nm against 3.24 /
# 10.72 Nm; 0.4 leaves room for a leg with 30 % less friction and 10 % more mass), holds
# it with the settle gains, fades kp and the hold torque out over release_s (the damping
# stays) and goes to Passive once the joints are still (braking.rest_speed_rad_per_s for
# braking.rest_hold_s), or rest_timeout_s after the release.
park:
  duration_s: 1.5                # at least: longer if the move would unload the foot (recover.max_unloading)
  hold_s: 0.3
  release_s: 0.5
  rest_timeout_s: 1.0
  max_friction_fraction: 0.4
  min_knee_bend_rad: 0.1         # the straightest pose considered: the straight knee is a singularity

# Settle and Recover end with the foot where the plan's stance has it. On the guide the
# hip moves vertically only, so with the foot stuck the joints reach the start pose only
# if the foot stands at its tip x: a landing that leaves it elsewhere (the baseline
# landing's fixed q [0.6, 0.6] at tip x -0.17 m) or a start from another pose is followed,
# after the move and its hold, by a hop: the set point moves to the start pose in a
# minimum-jerk of hop_blend_s under the thrust's gains, which lifts the foot across (the
# thrust's own start blend made the same hop from there: ~0.1 s airborne, landing a few cm
# over, then the foot slides back). Placed: within tolerance_m (tip x from the hip by
# model/'s kinematics), loaded (the stance check's force test) and the joints still for
# hold_s. Not placed by timeout_s after the hop began: on to Stance, and the thrust treats
# the foot as misplaced (its check armed late); a foot still unloaded then is
# Fault(stance_lost). Not hopped when a Stop is pending (Stance then honours it).
foot_placement:
  # 2 cm: the hop lands the foot a few cm over and the stiff hold slides it back until
  # stiction holds it (measured: 11.7 mm off with f_x 50 N, so ~4.3 kN/m at the foot with
  # the base free on its guide; mu 0.6 x 118 N = 71 N holds up to ~1.65 cm, a friction
  # coefficient above ~0.73 up to more than 2 cm: then every placement times out). From
  # 11.7 mm off the thrust's foot slid 3.8-4.0 mm in its first 0.25 s and the jumps went
  # on (apex +2.4 %); from the -0.17 m foot (0.118 rad of start error) it lifted.
  tolerance_m: 0.02
  hop_blend_s: 0.1
  hold_s: 0.2
  timeout_s: 1.0

safety:
  position_margin_rad: 0.01      # the tables keep 0.04 rad from the end stops
  speed_limit_factor: 1.25       # of the rated 20 rad/s: a fault (the speed guard keeps below 1.0)
  current_margin_a: 2.0          # above the 50 A peak: the drive's clamp has failed
  bus_voltage_range_v: [40.0, 60.0]  # 16-cell LiFePO4: 40 V empty, 58.4 V full
  max_stale_ticks: 5             # missed drive replies in a row (the campaign drops 1 in 100)
  max_tick_gap_s: 0.005          # a loop that stalls this long faults
  max_kp_nm_per_rad: 3000.0     # the drives' Kp/Kd ranges (config/firmware.yaml) must carry these
  max_kd_nm_s_per_rad: 25.0
  base_height_range_m: [0.0, 2.0]

estimation:
  # Observer bandwidth K: the residual lags the ground force by 1/K = 3.3 ms; the
  # sensor noise (0.05 A, 0.002 rad/s) makes < 1 N of it at this gain.
  observer_gain_per_s: 1000.0
  attach_n: 60.0                 # the authors' hardware thresholds
  release_n: 50.0
