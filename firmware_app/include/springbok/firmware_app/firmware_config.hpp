#pragma once
// config/firmware.yaml: the bus, the drives and their MIT ranges, the files the
// executive runs on, the loop, the tier-2 supervisor's thresholds, the log directory.
// Read strictly (model/strict_yaml.hpp): an unknown or missing key is refused naming
// file, line and key. Schema: docs/firmware.md.
#include <array>
#include <cstdint>
#include <string>

#include "springbok/firmware_app/mit_codec.hpp"
#include "springbok/model/leg_config.hpp"
#include "springbok/model/strict_yaml.hpp"

namespace springbok::firmware_app {

enum class TransportKind { kSocketCan, kSocketcand, kLoopback };
const char* to_string(TransportKind k);

struct BusConfig {
  TransportKind transport = TransportKind::kSocketcand;
  std::string interface = "can0";
  std::uint32_t bitrate_bps = 1000000;
  bool configure_interface = false;  ///< set the bitrate and start it via libsocketcan
  bool restart_after_bus_off = false;  ///< only between runs: a bus-off in a run latches
  std::string socketcand_host = "127.0.0.1";
  int socketcand_port = 29536;
  double connect_timeout_s = 10.0;
  double reply_timeout_s = 2.0;
};

/// The largest drive id: a reply carries its drive's id in its first byte.
inline constexpr std::uint32_t kMaxDriveId = 0xFF;

struct DriveConfig {
  std::string joint;           ///< "hip" or "knee"
  std::uint32_t id = 0;        ///< CAN id of the drive (its commands), 1..kMaxDriveId
  DriveRanges ranges;
};

struct LoopConfig {
  double rate_hz = 1000;
  int cpu = -1;                ///< CPU to pin the loop to (-1: leave it)
  int priority = 80;           ///< SCHED_FIFO priority when permitted
};

struct StartupConfig {
  double reply_timeout_s = 0.05;  ///< per probe of a drive
  int attempts = 5;
};

struct SupervisorConfig {
  double drive_silent_s = 0.020;
  double over_voltage_v = 58.0;
  int deadline_miss_streak = 5;
  double deadline_late_s = 0.0005;     ///< a tick that starts later than this counts as a miss
  double position_margin_rad = 0.2;    ///< beyond the leg's joint limits
  double velocity_limit_rad_per_s = 30; ///< above the leg's speed limit
  double damping_kd_nm_s_per_rad = 3.0;
  double rest_velocity_rad_per_s = 0.05;
  double rest_duration_s = 0.2;
  double shutdown_timeout_s = 3.0;
  /// A stop (SIGINT/SIGTERM, or after --jumps N) is the executive's controlled stop: a
  /// jump in progress is landed and recovered, then the leg parked; not in Passive by
  /// this long after the request, the damped state takes over.
  double stop_timeout_s = 12.0;
};

struct FirmwareConfig {
  std::string source;
  BusConfig bus;
  std::uint32_t host_id = 0;        ///< the id the drives reply on
  bool drives_report_bus_voltage = true;
  std::array<DriveConfig, 2> drives;  ///< hip, knee
  std::string leg_config_path;        ///< resolved against the config file's directory
  std::string executive_config_path;
  std::string thrust_table;
  std::string landing_mode;           ///< "optimized" | "baseline"
  LoopConfig loop;
  StartupConfig startup;
  SupervisorConfig supervisor;
  std::string log_dir;
};

FirmwareConfig load_firmware_config(const std::string& path);
FirmwareConfig parse_firmware_config(const std::string& yaml_text, const std::string& name, const std::string& base_dir = ".");

/// Cross-checks against the leg: the drives' ranges must carry the leg's limits
/// (torque range from Kt I_peak GR, or the replies saturate, up to twice it), and the supervisor's
/// over-voltage threshold lies above the pack's nominal voltage (else it latches at
/// tick 1). Throws ConfigError.
void check_against_leg(const FirmwareConfig& fw, const model::LegConfig& leg);

/// Cross-checks against the executive: its tick_s is the loop's period 1 / loop.rate_hz
/// (ConfigError on loop.rate_hz naming both files and keys), and its
/// safety.bus_voltage_range_v holds the pack's nominal voltage (else it faults at tick 1;
/// ConfigError on the executive's key naming the leg's battery.nominal_voltage_v).
void check_against_executive(const FirmwareConfig& fw, double executive_tick_s, double executive_min_bus_v, double executive_max_bus_v,
                             const std::string& executive_source, const model::LegConfig& leg);

/// Cross-checks the drives' gain ranges against the executive: it never commands gains
/// above its safety.max_kp_nm_per_rad / max_kd_nm_s_per_rad (it faults first), so the
/// drives' Kp and Kd ranges must carry those, or the wire would clamp its commands silently.
/// Throws ConfigError naming the drive's range key.
void check_gains_fit_drives(const FirmwareConfig& fw, double max_kp_nm_per_rad, double max_kd_nm_s_per_rad,
                            const std::string& executive_source);

}  // namespace springbok::firmware_app
