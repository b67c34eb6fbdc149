#pragma once
// Start-up on the bus, before the loop: every drive must answer a zero-gain probe
// (a drive answers every frame, in motor mode or not), its position must lie within
// the leg's joint limits, and only then is motor mode entered, drive by drive, each
// acknowledged. Any failure throws StartupError and nothing has been enabled, or (when
// motor mode was entered on one drive and not the other) every drive is sent exit.
#include <array>
#include <functional>
#include <stdexcept>

#include "springbok/firmware_app/firmware_config.hpp"
#include "springbok/firmware_app/mit_codec.hpp"
#include "springbok/firmware_app/run_log.hpp"
#include "springbok/firmware_app/transport.hpp"
#include "springbok/model/leg_config.hpp"

namespace springbok::firmware_app {

class StartupError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StartupReport {
  std::array<DriveReply, 2> probe;        ///< hip, knee: the first answers
  std::array<int, 2> probes_needed{};     ///< attempts until each answered
};

/// `log_frame` (may be empty) sees every frame sent and received.
StartupReport start_drives(Transport& bus, const FirmwareConfig& config, const model::LegConfig& leg,
                           const std::function<void(const FrameRecord&)>& log_frame,
                           const std::function<std::int64_t()>& now_us);

}  // namespace springbok::firmware_app
