#include "springbok/firmware_app/firmware_config.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

namespace springbok::firmware_app {

using model::Bound;
using model::StrictNode;

const char* to_string(TransportKind k) {
  switch (k) {
    case TransportKind::kSocketCan: return "socketcan";
    case TransportKind::kSocketcand: return "socketcand";
    case TransportKind::kLoopback: return "loopback";
  }
  return "?";
}

namespace {

std::string resolve(const std::string& base_dir, const std::string& p) {
  if (p.empty() || p[0] == '/' || base_dir.empty()) return p;
  return base_dir + "/" + p;
}

std::string format(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

// A drive range of the MIT encoding (protocols.md): `uint = (x - min) (2^bits - 1) /
// (max - min)`. Position, velocity and torque are signed fields the drive decodes
// symmetrically (min = -max: a zero command is the middle code, so a one-sided range
// would send 0 Nm as a large torque); the gains start at 0 (zero gain must be sendable:
// the damped safe state has Kp = 0) and the bus voltage at 0 V. Each has a ceiling far
// above any drive of this class (docs/config.md), so that a typo of a few orders of
// magnitude (1e308, x100) is refused, not encoded.
enum class RangeKind { kSymmetric, kFromZero };
ValueRange range(const StrictNode& n, const std::string& key, RangeKind kind, double ceiling, const char* unit) {
  const auto v = n.interval(key);
  const bool shape_ok = kind == RangeKind::kSymmetric ? v[0] == -v[1] : v[0] == 0.0;
  if (!shape_ok || v[1] > ceiling)
    n.fail(key, std::string("expected ") + (kind == RangeKind::kSymmetric ? "[-max, max]" : "[0, max]") + " with max <= " +
                    format(ceiling) + " " + unit + " (the drive's MIT encoding: " +
                    (kind == RangeKind::kSymmetric ? "a signed field decoded symmetrically about zero" : "starting at zero") +
                    "), got [" + format(v[0]) + ", " + format(v[1]) + "]");
  return {v[0], v[1]};
}

// The ceilings (docs/config.md): the MIT firmware defaults are +-12.5 rad, +-65 rad/s,
// Kp 0..500, Kd 0..5, and +-I_max Kt GR (112.5 Nm on this leg's drives); the shipped
// gains go to Kp 3000 and Kd 25.
constexpr double kMaxPositionRangeRad = 100.0;     // 16 bits: 3 mrad a count at the ceiling
constexpr double kMaxVelocityRangeRadPerS = 500.0;  // 12 bits: 0.24 rad/s a count
constexpr double kMaxKpRange = 10000.0;            // Nm/rad
constexpr double kMaxKdRange = 100.0;              // Nm s/rad
constexpr double kMaxTorqueRangeNm = 1000.0;       // 12 bits: 0.5 Nm a count
constexpr double kMaxBusVoltageRangeV = 200.0;     // 8 bits

DriveConfig read_drive(const StrictNode& d, const std::string& joint) {
  DriveConfig c;
  c.joint = joint;
  // A reply comes on the host id and names its drive in its first byte (the MIT
  // protocol, docs/firmware.md), so a drive's id must fit that byte: an id of 258
  // would be answered as 2. 0 is the protocol's default host id, never a drive's.
  // Read unbounded so that every id out of range gets this message (an id past the
  // 11-bit CAN range too: its reply byte would alias just the same).
  const int id = d.integer("id", std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
  if (id < 1 || id > static_cast<int>(kMaxDriveId))
    d.fail("id", "expected a drive id of 1 to " + std::to_string(kMaxDriveId) + ", got " + std::to_string(id) +
                     (id < 1 ? std::string(": 0 is the protocol's host id, never a drive's")
                             : ": a reply names its drive in one byte, so a larger id would be read as id " +
                                   std::to_string(id & 0xFF)));
  c.id = static_cast<std::uint32_t>(id);
  const StrictNode r = d.child("ranges");
  c.ranges.position_rad = range(r, "position_rad", RangeKind::kSymmetric, kMaxPositionRangeRad, "rad");
  c.ranges.velocity_rad_per_s = range(r, "velocity_rad_per_s", RangeKind::kSymmetric, kMaxVelocityRangeRadPerS, "rad/s");
  c.ranges.kp_nm_per_rad = range(r, "kp_nm_per_rad", RangeKind::kFromZero, kMaxKpRange, "Nm/rad");
  c.ranges.kd_nm_s_per_rad = range(r, "kd_nm_s_per_rad", RangeKind::kFromZero, kMaxKdRange, "Nm s/rad");
  c.ranges.torque_nm = range(r, "torque_nm", RangeKind::kSymmetric, kMaxTorqueRangeNm, "Nm");
  c.ranges.bus_voltage_v = range(r, "bus_voltage_v", RangeKind::kFromZero, kMaxBusVoltageRangeV, "V");
  return c;
}

FirmwareConfig read(const StrictNode& root, const std::string& base_dir) {
  FirmwareConfig c;
  const StrictNode bus = root.child("bus");
  const std::string t = bus.string("transport", {"socketcan", "socketcand", "loopback"});
  c.bus.transport = t == "socketcan" ? TransportKind::kSocketCan : t == "socketcand" ? TransportKind::kSocketcand : TransportKind::kLoopback;
  c.bus.interface = bus.string("interface");
  if (c.bus.interface.empty() || c.bus.interface.size() > 15) bus.fail("interface", "expected an interface name of 1 to 15 characters");
  c.bus.bitrate_bps = static_cast<std::uint32_t>(bus.integer("bitrate_bps", 10000, 1000000));
  c.bus.configure_interface = bus.boolean("configure_interface");
  c.bus.restart_after_bus_off = bus.boolean("restart_after_bus_off");
  const StrictNode sc = bus.child("socketcand");
  c.bus.socketcand_host = sc.string("host");
  c.bus.socketcand_port = sc.integer("port", 1, 65535);
  c.bus.connect_timeout_s = sc.number_in("connect_timeout_s", 0.0, 600.0);
  c.bus.reply_timeout_s = sc.number_in("reply_timeout_s", 0.001, 60.0);

  const StrictNode drives = root.child("drives");
  c.host_id = static_cast<std::uint32_t>(drives.integer("host_id", 0, 0x7FF));
  c.drives_report_bus_voltage = drives.boolean("report_bus_voltage");
  c.drives[0] = read_drive(drives.child("hip"), "hip");
  c.drives[1] = read_drive(drives.child("knee"), "knee");
  if (c.drives[0].id == c.drives[1].id)
    drives.child("knee").fail("id", "expected the knee's id to differ from the hip's (both " + std::to_string(c.drives[0].id) +
                                        "): their replies could not be told apart");
  for (const auto& d : c.drives)
    if (d.id == c.host_id) drives.fail("host_id", "expected the host id to differ from every drive id");

  c.leg_config_path = resolve(base_dir, root.string("leg_config"));
  c.executive_config_path = resolve(base_dir, root.string("executive_config"));
  c.thrust_table = root.string("thrust_table");
  c.landing_mode = root.string("landing_mode", {"optimized", "baseline"});

  const StrictNode loop = root.child("loop");
  c.loop.rate_hz = loop.number_in("rate_hz", 100.0, 4000.0);
  c.loop.cpu = loop.integer("cpu", -1, 1023);
  c.loop.priority = loop.integer("priority", 1, 99);

  const StrictNode st = root.child("startup");
  c.startup.reply_timeout_s = st.number_in("reply_timeout_s", 0.001, 10.0);
  c.startup.attempts = st.integer("attempts", 1, 100);

  const StrictNode s = root.child("supervisor");
  const double period = 1.0 / c.loop.rate_hz;
  c.supervisor.drive_silent_s = s.number_in("drive_silent_s", period, 1.0);
  c.supervisor.over_voltage_v =
      s.number("over_voltage_v", Bound::kPositive, kMaxBusVoltageRangeV, "V");
  c.supervisor.deadline_miss_streak = s.integer("deadline_miss_streak", 1, 1000);
  c.supervisor.deadline_late_s = s.number_in("deadline_late_s", 0.0, 1.0);
  // A reply beyond the joint limits by a radian is an end-stop hit or a wrong zero already.
  c.supervisor.position_margin_rad = s.number_in("position_margin_rad", 0.0, 1.0);
  c.supervisor.velocity_limit_rad_per_s =
      s.number("velocity_limit_rad_per_s", Bound::kPositive, kMaxVelocityRangeRadPerS, "rad/s");
  c.supervisor.damping_kd_nm_s_per_rad =
      s.number("damping_kd_nm_s_per_rad", Bound::kPositive, kMaxKdRange, "Nm s/rad");
  c.supervisor.rest_velocity_rad_per_s =
      s.number("rest_velocity_rad_per_s", Bound::kPositive, 1.0, "rad/s");
  c.supervisor.rest_duration_s = s.number_in("rest_duration_s", 0.0, 10.0);
  c.supervisor.shutdown_timeout_s = s.number_in("shutdown_timeout_s", 0.0, 60.0);
  c.supervisor.stop_timeout_s = s.number_in("stop_timeout_s", 0.0, 60.0);
  for (const auto& d : c.drives) {
    if (c.supervisor.damping_kd_nm_s_per_rad > d.ranges.kd_nm_s_per_rad.max)
      s.fail("damping_kd_nm_s_per_rad", "expected a damping within the drives' Kd range (at most " + std::to_string(d.ranges.kd_nm_s_per_rad.max) + ")");
    if (c.drives_report_bus_voltage && c.supervisor.over_voltage_v >= d.ranges.bus_voltage_v.max)
      s.fail("over_voltage_v", "expected a threshold below the top of the drives' bus_voltage_v range (" +
                                   std::to_string(d.ranges.bus_voltage_v.max) + " V), where the reply saturates");
  }

  c.log_dir = resolve(base_dir, root.child("log").string("dir"));
  return c;
}

std::string dir_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
}

}  // namespace

FirmwareConfig load_firmware_config(const std::string& path) {
  const auto doc = model::StrictDocument::from_file(path);
  FirmwareConfig c = model::read_strict(doc, [&](const StrictNode& root) { return read(root, dir_of(path)); });
  c.source = path;
  return c;
}

FirmwareConfig parse_firmware_config(const std::string& yaml_text, const std::string& name, const std::string& base_dir) {
  const auto doc = model::StrictDocument::from_string(yaml_text, name);
  FirmwareConfig c = model::read_strict(doc, [&](const StrictNode& root) { return read(root, base_dir); });
  c.source = name;
  return c;
}

namespace {
constexpr double kMaxTorqueRangeOverPeak = 2.0;
}  // namespace

void check_against_leg(const FirmwareConfig& fw, const model::LegConfig& leg) {
  // The bus sits at the pack's voltage: a threshold at or below it latches at tick 1.
  const double pack_v = leg.battery.nominal_voltage_v;
  if (fw.supervisor.over_voltage_v <= pack_v) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "expected an over-voltage threshold above the pack's nominal %g V (battery.nominal_voltage_v, leg config %s), got %g V",
                  pack_v, leg.source.c_str(), fw.supervisor.over_voltage_v);
    throw model::ConfigError(fw.source, 0, 0, "supervisor.over_voltage_v", buf);
  }
  for (int j = 0; j < 2; ++j) {
    const DriveRanges& r = fw.drives[j].ranges;
    const model::JointConfig& jc = leg.joints[j];
    const model::ActuatorConfig& a = leg.actuators[j];
    const std::string where = "drives." + fw.drives[j].joint + ".ranges.";
    auto refuse = [&](const std::string& key, const std::string& why) {
      throw model::ConfigError(fw.source, 0, 0, where + key, why + " (leg config " + leg.source + ")");
    };
    if (r.position_rad.min > jc.position_min_rad || r.position_rad.max < jc.position_max_rad)
      refuse("position_rad", "expected a range covering the joint's position limits");
    if (r.velocity_rad_per_s.min > -jc.velocity_limit_rad_per_s || r.velocity_rad_per_s.max < jc.velocity_limit_rad_per_s)
      refuse("velocity_rad_per_s", "expected a range covering the joint's velocity limit");
    // The reply's torque field is Kt i_q / eta; at the peak current it must not saturate.
    // The drive's own range is +-I_max Kt GR of its firmware; a configured range more than
    // twice the leg's peak is not that drive's (and halves the resolution of every command).
    const double peak_nm = a.peak_current_a * a.kt_nm_per_a / a.eta();
    if (r.torque_nm.min > -peak_nm * (1 - 1e-12) || r.torque_nm.max < peak_nm * (1 - 1e-12) ||
        r.torque_nm.max > kMaxTorqueRangeOverPeak * peak_nm) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "expected a range covering +-I_peak Kt GR = +-%.6g Nm and within +-%.6g Nm, got [%.6g, %.6g]",
                    peak_nm, kMaxTorqueRangeOverPeak * peak_nm, r.torque_nm.min, r.torque_nm.max);
      refuse("torque_nm", buf);
    }
  }
}

void check_gains_fit_drives(const FirmwareConfig& fw, double max_kp_nm_per_rad, double max_kd_nm_s_per_rad,
                            const std::string& executive_source) {
  for (const DriveConfig& d : fw.drives) {
    auto refuse = [&](const char* key, const char* gain, double range_max, double exec_max) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "expected a range up to the executive's safety.max_%s = %g (%s); the drive's %g would clamp its "
                    "commands on the wire",
                    gain, exec_max, executive_source.c_str(), range_max);
      throw model::ConfigError(fw.source, 0, 0, "drives." + d.joint + ".ranges." + key, buf);
    };
    if (d.ranges.kp_nm_per_rad.max < max_kp_nm_per_rad)
      refuse("kp_nm_per_rad", "kp_nm_per_rad", d.ranges.kp_nm_per_rad.max, max_kp_nm_per_rad);
    if (d.ranges.kd_nm_s_per_rad.max < max_kd_nm_s_per_rad)
      refuse("kd_nm_s_per_rad", "kd_nm_s_per_rad", d.ranges.kd_nm_s_per_rad.max, max_kd_nm_s_per_rad);
  }
}

void check_against_executive(const FirmwareConfig& fw, double executive_tick_s, double executive_min_bus_v, double executive_max_bus_v,
                             const std::string& executive_source, const model::LegConfig& leg) {
  // Both are decimal literals of one period: 1 / rate_hz and tick_s differ by rounding
  // only (an ulp, 2e-16 relative) when they agree; 1e-9 leaves that and nothing real.
  const double period_s = 1.0 / fw.loop.rate_hz;
  if (std::fabs(executive_tick_s - period_s) > 1e-9 * period_s) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "expected the executive's tick_s (%s) to be 1 / loop.rate_hz (%s): tick_s %g s, rate_hz %g Hz (period %g s)",
                  executive_source.c_str(), fw.source.c_str(), executive_tick_s, fw.loop.rate_hz, period_s);
    throw model::ConfigError(fw.source, 0, 0, "loop.rate_hz", buf);
  }
  // The executive faults outside its bus range: the pack's voltage must lie inside it.
  const double pack_v = leg.battery.nominal_voltage_v;
  if (executive_min_bus_v >= pack_v || executive_max_bus_v <= pack_v) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "expected a range around the pack's nominal %g V (battery.nominal_voltage_v, leg config %s): "
                  "under-voltage %g V, over-voltage %g V",
                  pack_v, leg.source.c_str(), executive_min_bus_v, executive_max_bus_v);
    throw model::ConfigError(executive_source, 0, 0, "safety.bus_voltage_range_v", buf);
  }
}

}  // namespace springbok::firmware_app
