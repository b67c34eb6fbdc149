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

ValueRange range(const StrictNode& n, const std::string& key) {
  const auto v = n.interval(key);
  return {v[0], v[1]};
}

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
  c.ranges.position_rad = range(r, "position_rad");
  c.ranges.velocity_rad_per_s = range(r, "velocity_rad_per_s");
  c.ranges.kp_nm_per_rad = range(r, "kp_nm_per_rad");
  c.ranges.kd_nm_s_per_rad = range(r, "kd_nm_s_per_rad");
  c.ranges.torque_nm = range(r, "torque_nm");
  c.ranges.bus_voltage_v = range(r, "bus_voltage_v");
  if (c.ranges.kp_nm_per_rad.min != 0 || c.ranges.kd_nm_s_per_rad.min != 0)
    r.fail("kp_nm_per_rad", "expected gain ranges starting at 0 (zero gain must be sendable: the damped safe state has Kp = 0)");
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
  c.supervisor.over_voltage_v = s.number("over_voltage_v", Bound::kPositive);
  c.supervisor.deadline_miss_streak = s.integer("deadline_miss_streak", 1, 1000);
  c.supervisor.deadline_late_s = s.number_in("deadline_late_s", 0.0, 1.0);
  c.supervisor.position_margin_rad = s.number("position_margin_rad", Bound::kNonNegative);
  c.supervisor.velocity_limit_rad_per_s = s.number("velocity_limit_rad_per_s", Bound::kPositive);
  c.supervisor.damping_kd_nm_s_per_rad = s.number("damping_kd_nm_s_per_rad", Bound::kPositive);
  c.supervisor.rest_velocity_rad_per_s = s.number("rest_velocity_rad_per_s", Bound::kPositive);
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
    const double peak_nm = a.peak_current_a * a.kt_nm_per_a / a.eta();
    if (r.torque_nm.min > -peak_nm * (1 - 1e-12) || r.torque_nm.max < peak_nm * (1 - 1e-12)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "expected a range covering +-I_peak Kt GR = +-%.6g Nm", peak_nm);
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
