# The leg computer's program, firmware_app (docs/firmware.md). SI units, radians;
# every key names its unit. Paths are relative to this file's directory.

bus:
  transport: socketcand          # socketcan (the leg's can0) | socketcand (CAN over TCP) | loopback (tests)
  interface: can0
  bitrate_bps: 1000000           # 1 Mbit/s: two drives, command + reply each, at 1 kHz load it ~50 %
  configure_interface: false     # true: set the bitrate and start can0 via libsocketcan (CAP_NET_ADMIN)
  restart_after_bus_off: false   # true: restart a bus-off interface at start-up (a bus-off in a run latches)
  socketcand:
    host: 127.0.0.1
    port: 29536                  # socketcand's default
    connect_timeout_s: 10.0      # retry a refused connection this long (the server may still be starting)
    reply_timeout_s: 2.0         # per handshake answer

drives:
  host_id: 0                     # the id the drives reply on
  report_bus_voltage: true       # 7-byte replies carry the bus voltage (mit_codec.hpp); false: 6-byte replies
  # Ranges of the drives' firmware (MIT protocol; ../shared/reference/protocols.md). The
  # torque range is +-I_peak Kt GR = +-50 A * 0.045 Nm/A * 50 = +-112.5 Nm for this leg
  # (config/awesome_leg.yaml); the loader refuses a range that would saturate the replies.
  # Kp and Kd are link-side gains: the thrust plays at Kp 3000 Nm/rad, Kd 20 Nm s/rad
  # (config/executive.yaml), beyond the protocol's default 0..500 / 0..5, so this leg's
  # drives are flashed with 0..3000 / 0..25 (12-bit wire steps of 0.73 Nm/rad and
  # 0.0061 Nm s/rad); start-up refuses ranges below the executive's safety.max_kp/max_kd.
  hip:
    id: 1
    ranges:
      position_rad: [-12.5, 12.5]
      velocity_rad_per_s: [-65.0, 65.0]
      kp_nm_per_rad: [0.0, 3000.0]
      kd_nm_s_per_rad: [0.0, 25.0]
      torque_nm: [-112.5, 112.5]
      bus_voltage_v: [0.0, 63.75]   # 8 bits, 0.25 V a count
  knee:
    id: 2
    ranges:
      position_rad: [-12.5, 12.5]
      velocity_rad_per_s: [-65.0, 65.0]
      kp_nm_per_rad: [0.0, 3000.0]
      kd_nm_s_per_rad: [0.0, 25.0]
      torque_nm: [-112.5, 112.5]
      bus_voltage_v: [0.0, 63.75]

leg_config: awesome_leg.yaml
executive_config: executive.yaml
thrust_table: max_height             # a compiled table of trajectories/generated/ (offline_opt takeoff --table)
landing_mode: optimized          # optimized (the landing table) | baseline (config/landing.yaml's fixed landing)

loop:
  rate_hz: 1000.0
  cpu: 1                         # pin the loop here when permitted (-1: leave it)
  priority: 80                   # SCHED_FIFO priority when permitted

startup:
  reply_timeout_s: 0.05          # per probe of a drive
  attempts: 5

supervisor:                      # tier 2 (docs/firmware.md), independent of the executive
  drive_silent_s: 0.020          # the drives' own watchdog goes limp at ~25 ms: trip before it
  over_voltage_v: 58.0           # regeneration pumping the 51.2 V bus (16 LiFePO4 cells full: 58.4 V)
  deadline_miss_streak: 5        # this many missed deadlines in a row latch
  deadline_late_s: 0.0005        # a tick starting later than half a period past its deadline is a miss
  position_margin_rad: 0.2       # a reply beyond the leg's joint limits by more than this is out of range
  velocity_limit_rad_per_s: 30.0 # above the leg's 20 rad/s limit (the executive trips first)
  damping_kd_nm_s_per_rad: 3.0   # the damped safe state: Kp 0, this Kd (within the landing table's 0..5.8)
  rest_velocity_rad_per_s: 0.05  # at rest: every joint slower than this ...
  rest_duration_s: 0.2           # ... this long (then exit motor mode)
  shutdown_timeout_s: 3.0        # leave the damped state after this even if not at rest (falls of < 1 m take < 0.5 s)
  # A stop (SIGINT/SIGTERM, or after --jumps N) asks the executive for its controlled stop:
  # a jump in progress lands, brakes and recovers (<= ~5 s from a thrust's start), then the
  # leg parks (move >= 1.5 s, hold 0.3 s, release 0.5 s, still <= 1 s). Not in Passive by
  # this long after the request: the damped state above.
  stop_timeout_s: 12.0

log:
  dir: ../out/firmware_logs
