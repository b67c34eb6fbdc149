# Settings of the leg simulator (sim/, docs/sim.md). SI units, radians; every key
# names its unit. The leg itself is config/awesome_leg.yaml.

integrator:                      # SUNDIALS 6.4 (docs/sim.md, "State and integrator")
  method: arkode_erk                   # arkode_erk (in the loop) | cvode (Adams/BDF: the reference)
  erk_table: ARKODE_DORMAND_PRINCE_7_4_5  # arkode_erk: ARKODE_DORMAND_PRINCE_7_4_5 | ARKODE_VERNER_8_5_6 | ARKODE_FEHLBERG_13_7_8
  relative_tolerance: 1.0e-10
  absolute_tolerance_si: 1.0e-12       # on q [m, rad] and v [m/s, rad/s]
  energy_absolute_tolerance_j: 1.0e-9  # on the battery/loss energy integrals
  adams_max_order: 12                  # rigid phases: Adams-Moulton
  bdf_max_order: 5                     # compliant contact: BDF
  adams_nonlinear_solver: newton       # newton (dense DQ Jacobian) | fixed_point
  max_steps_per_tick: 200000

control:
  rate_hz: 1000.0                # controller tick; commands held for one tick

contact:
  model: rigid                   # rigid (impact map + constrained stance) | compliant
  impact_map: coulomb            # coulomb | sticking | vertical_impulse (model/impact.hpp)
  projection_position_tolerance_m: 1.0e-9    # stance drift that triggers a projection at a tick
  projection_velocity_tolerance_mps: 1.0e-9
  compliant:                     # spring-damper normal force, regularised friction
    stiffness_n_per_m: 1.0e5
    # c = 2 zeta sqrt(k M_total). A clamped spring-damper (no pulling) rebounds with
    # restitution ~0.13 at zeta = 1 and unloads the foot after the impact peak by
    # ~ M v omega / (8 zeta^3); zeta = 5 keeps the contact plastic and loaded up to
    # k = 1e7 N/m, as the rigid model's inelastic impact assumes (docs/sim.md).
    damping_ratio: 5.0
    friction_regularisation_velocity_mps: 1.0e-3

sensors:
  seed: 20231014
  encoder_resolution_rad: 7.67e-6      # 14-bit motor encoder through 50:1: 2 pi / (16384 * 50)
  position_noise_std_rad: 0.0
  velocity_filter_cutoff_hz: 200.0     # low-pass on the 1 kHz finite difference
  velocity_noise_std_rad_per_s: 0.002
  current_resolution_a: 0.01
  current_noise_std_a: 0.05
  missed_reply_probability: 0.0        # a drive reply lost on the bus: reading held, marked stale

ground:
  height_m: 0.0                  # where the tip lands; the executive assumes 0 (campaign: +-0.02)

guide:
  lower_end_hip_height_m: 0.05   # the base's end stop on the guide (hip height above ground)

settle:                          # settled: all |v| below the threshold this long in stance
  velocity_threshold_si: 1.0e-2
  duration_s: 0.05

max_events: 10000
