#include "springbok/firmware_app/startup.hpp"

#include <cstdio>

namespace springbok::firmware_app {

namespace {

struct Bus {
  Transport& t;
  const FirmwareConfig& c;
  const std::function<void(const FrameRecord&)>& log;
  const std::function<std::int64_t()>& now_us;

  void send(const CanFrame& f) {
    if (log) log(FrameRecord{now_us(), f, false, 0});
    if (!t.send(f)) throw StartupError("start-up: cannot send to drive id " + std::to_string(f.id) + " on " + t.describe() + " (transmit queue full or link lost)");
  }
  // Collects replies for up to the timeout; returns which drives answered.
  std::array<bool, 2> collect(std::array<DriveReply, 2>& replies, const std::array<bool, 2>& wanted, const char* step) {
    std::array<bool, 2> got{};
    const std::int64_t deadline = now_us() + static_cast<std::int64_t>(c.startup.reply_timeout_s * 1e6);
    std::array<RxFrame, 32> rx;
    while (true) {
      const std::int64_t left = deadline - now_us();
      if ((got[0] || !wanted[0]) && (got[1] || !wanted[1])) break;
      if (left <= 0) break;
      t.wait_readable(left);
      const std::size_t n = t.receive(rx);
      for (std::size_t i = 0; i < n; ++i) {
        if (log) log(FrameRecord{now_us(), rx[i].frame, rx[i].is_error, rx[i].error_classes});
        if (rx[i].is_error) {
          char buf[96];
          std::snprintf(buf, sizeof buf, "error frame (classes 0x%X)", static_cast<unsigned>(rx[i].error_classes));
          throw StartupError(std::string("start-up, ") + step + ": " + buf + " on " + t.describe() +
                             ((rx[i].error_classes & bus_error::kBusOff) ? ": the bus is off (check wiring and termination; restart_after_bus_off)" : ""));
        }
        const CanFrame& f = rx[i].frame;
        if (f.id != c.host_id || f.dlc < 1) continue;
        for (int j = 0; j < 2; ++j)
          if (c.drives[j].id == f.data[0]) {
            std::string why;
            const auto r = decode_reply(f, c.drives[j].ranges, &why);
            if (!r) throw StartupError("start-up, " + std::string(step) + ": drive " + c.drives[j].joint + " (id " + std::to_string(c.drives[j].id) + ") sent a malformed reply: " + why);
            replies[j] = *r;
            got[j] = true;
          }
      }
    }
    return got;
  }
};

}  // namespace

StartupReport start_drives(Transport& transport, const FirmwareConfig& config, const model::LegConfig& leg,
                           const std::function<void(const FrameRecord&)>& log_frame, const std::function<std::int64_t()>& now_us) {
  Bus bus{transport, config, log_frame, now_us};
  StartupReport report;
  // 1. Every drive answers a zero-gain probe (harmless in or out of motor mode).
  std::array<bool, 2> answered{};
  for (int attempt = 1; attempt <= config.startup.attempts && !(answered[0] && answered[1]); ++attempt) {
    for (int j = 0; j < 2; ++j)
      if (!answered[j]) bus.send(encode_command(config.drives[j].id, DriveCommand{}, config.drives[j].ranges));
    const std::array<bool, 2> want{!answered[0], !answered[1]};
    const auto got = bus.collect(report.probe, want, "probing the drives");
    for (int j = 0; j < 2; ++j)
      if (got[j] && !answered[j]) {
        answered[j] = true;
        report.probes_needed[j] = attempt;
      }
  }
  for (int j = 0; j < 2; ++j)
    if (!answered[j]) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "start-up: drive %s (id %u) did not reply to %d probes (%.3g s each) on %s; nothing was enabled",
                    config.drives[j].joint.c_str(), static_cast<unsigned>(config.drives[j].id), config.startup.attempts,
                    config.startup.reply_timeout_s, transport.describe().c_str());
      throw StartupError(buf);
    }
  // 2. Positions within the leg's limits (the encoders are zeroed and the leg is where we think).
  for (int j = 0; j < 2; ++j) {
    const model::JointConfig& jc = leg.joints[j];
    const double q = report.probe[j].position_rad;
    if (q < jc.position_min_rad || q > jc.position_max_rad) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "start-up: drive %s reports %.4f rad, outside the joint's limits [%g, %g] rad (%s): "
                    "move the leg or re-zero the encoder; nothing was enabled",
                    config.drives[j].joint.c_str(), q, jc.position_min_rad, jc.position_max_rad, leg.source.c_str());
      throw StartupError(buf);
    }
  }
  // 3. Motor mode, each acknowledged; if one refuses, the other is disabled again.
  std::array<bool, 2> enabled{};
  std::array<DriveReply, 2> ack{};
  for (int attempt = 1; attempt <= config.startup.attempts && !(enabled[0] && enabled[1]); ++attempt) {
    for (int j = 0; j < 2; ++j)
      if (!enabled[j]) bus.send(special_frame(config.drives[j].id, SpecialCommand::kEnterMotorMode));
    const auto got = bus.collect(ack, {!enabled[0], !enabled[1]}, "entering motor mode");
    for (int j = 0; j < 2; ++j) enabled[j] = enabled[j] || got[j];
  }
  if (!(enabled[0] && enabled[1])) {
    for (int j = 0; j < 2; ++j) transport.send(special_frame(config.drives[j].id, SpecialCommand::kExitMotorMode));
    const int j = enabled[0] ? 1 : 0;
    throw StartupError("start-up: drive " + config.drives[j].joint + " did not acknowledge entering motor mode; both sent exit");
  }
  return report;
}

}  // namespace springbok::firmware_app
