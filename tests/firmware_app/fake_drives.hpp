#pragma once
// Test doubles for the loop's core over the loopback bus: two MIT drives that answer
// every frame (state, optional bus voltage), can fall silent or misbehave on demand;
// and a scripted stand-in for the executive (so that phases and bad commands can be
// forced at chosen ticks without the real one's physics).
#include <cmath>
#include <vector>

#include "springbok/firmware_app/controller.hpp"
#include "springbok/firmware_app/firmware_config.hpp"
#include "springbok/firmware_app/loopback_transport.hpp"
#include "springbok/firmware_app/mit_codec.hpp"
#include "springbok/model/leg_config.hpp"
#include "springbok/model/leg_model.hpp"

namespace springbok::firmware_app::testing {

inline const FirmwareConfig& test_config() {
  static const FirmwareConfig c = load_firmware_config(SPRINGBOK_CONFIG_DIR "/firmware.yaml");
  return c;
}
inline const model::Model& test_model() {
  static const model::Model m = model::Model::from_config(model::load_leg_config(SPRINGBOK_CONFIG_DIR "/awesome_leg.yaml"));
  return m;
}

struct SentFrame {
  std::uint64_t tick;
  CanFrame frame;
};

class FakeDrives {
 public:
  explicit FakeDrives(LoopbackTransport& bus, const FirmwareConfig& c = test_config()) : bus_(bus), c_(c) {}
  struct Drive {
    double position_rad = 0.1, velocity_rad_per_s = 0, torque_nm = 0, bus_voltage_v = 50.0;
    bool silent = false, motor_mode = false;
  };
  std::array<Drive, 2> drive;
  std::vector<SentFrame> sent;  ///< every frame the host sent, with the tick it was answered in

  /// Answers what the host sent since the last call (as drives on a bus would within
  /// the millisecond).
  void service(std::uint64_t tick) {
    for (const CanFrame& f : bus_.take_sent()) {
      sent.push_back({tick, f});
      for (int j = 0; j < 2; ++j) {
        if (f.id != c_.drives[j].id) continue;
        if (const auto s = as_special(f)) {
          if (*s == SpecialCommand::kEnterMotorMode) drive[j].motor_mode = true;
          if (*s == SpecialCommand::kExitMotorMode) drive[j].motor_mode = false;
        }
        if (drive[j].silent) continue;
        DriveReply r{static_cast<std::uint8_t>(c_.drives[j].id), drive[j].position_rad, drive[j].velocity_rad_per_s, drive[j].torque_nm};
        r.has_bus_voltage = c_.drives_report_bus_voltage;
        r.bus_voltage_v = drive[j].bus_voltage_v;
        bus_.inject_frame(encode_reply(static_cast<std::uint8_t>(c_.drives[j].id), r, c_.drives[j].ranges, c_.host_id));
      }
    }
  }
  /// Frames sent to joint j from tick `from` on.
  std::vector<CanFrame> to(int j, std::uint64_t from = 0) const {
    std::vector<CanFrame> out;
    for (const SentFrame& s : sent)
      if (s.tick >= from && s.frame.id == c_.drives[j].id) out.push_back(s.frame);
    return out;
  }

 private:
  LoopbackTransport& bus_;
  const FirmwareConfig& c_;
};

/// A stand-in executive: Passive -> (Start) Stance -> (Jump) Thrust 100 ticks -> Flight
/// 150 ticks -> Braking 100 ticks -> Stance, jumps_completed + 1; (Stop) -> Passive.
/// Holds each joint at 0.1 rad with Kp 40, Kd 1, 2 Nm feed-forward in every phase but
/// Passive (Kp 0). `nan_at_tick` poisons the hip's torque once.
class ScriptedExecutive final : public TickStepper {
 public:
  long nan_at_tick = -1;
  bool ignore_stop = false;  ///< a stance that never honours Request::kStop
  long ticks = 0;
  std::vector<fsm::Inputs> seen;

  const fsm::Outputs& step(const fsm::Inputs& in) override {
    seen.push_back(in);
    using fsm::Phase;
    switch (out_.phase) {
      case Phase::kPassive:
        if (in.request == fsm::Request::kStart) enter(Phase::kStance);
        break;
      case Phase::kStance:
        if (in.request == fsm::Request::kJump) enter(Phase::kThrust);
        if (in.request == fsm::Request::kStop && !ignore_stop) enter(Phase::kPassive);
        break;
      case Phase::kThrust:
        if (in_phase_ >= 100) enter(Phase::kFlight);
        break;
      case Phase::kFlight:
        if (in_phase_ >= 150) enter(Phase::kBraking);
        break;
      case Phase::kBraking:
        if (in_phase_ >= 100) {
          ++out_.jumps_completed;
          enter(Phase::kStance);
        }
        break;
      default: break;
    }
    ++in_phase_;
    out_.contact = out_.phase != Phase::kFlight;
    for (auto& j : out_.joints) {
      j = fsm::JointCommand{0.1, 0, out_.phase == Phase::kPassive ? 0.0 : 40.0, 1.0, out_.phase == Phase::kPassive ? 0.0 : 2.0};
    }
    if (ticks == nan_at_tick) out_.joints[0].torque_ff_nm = std::nan("");
    out_.base_height_m = 0.001 * static_cast<double>(ticks) + in.joints[0].position_rad;  // depends on inputs: replay sees it
    ++ticks;
    return out_;
  }
  fsm::Phase phase() const { return out_.phase; }

 private:
  void enter(fsm::Phase p) {
    out_.phase = p;
    in_phase_ = 0;
  }
  fsm::Outputs out_{};
  int in_phase_ = 0;
};

/// The loop core under a fake clock: tick k at k ms, drives answering in between.
struct Rig {
  LoopbackTransport bus{4096};
  FakeDrives drives{bus};
  ScriptedExecutive exec;
  Controller ctrl;
  explicit Rig(int jumps = 0, LogWriter* log = nullptr) : ctrl(test_config(), test_model(), bus, exec, jumps, log) {}
  /// One tick at its deadline (late by `late_ns`), then the drives answer.
  void tick(std::int64_t late_ns = 0) {
    const std::uint64_t k = ctrl.tick_index();
    ctrl.tick(TickTime{static_cast<std::int64_t>(k) * 1000000 + late_ns, late_ns, 0});
    drives.service(k);
  }
  void run(int n) {
    for (int i = 0; i < n && !ctrl.done(); ++i) tick();
  }
  void run_until(fsm::Phase p, int max_ticks = 100000) {
    for (int i = 0; i < max_ticks && exec.phase() != p && !ctrl.done(); ++i) tick();
  }
};

/// Whether a frame is the supervisor's damping: Kp 0, the configured Kd, no feed-forward.
inline bool is_damping(const CanFrame& f, int joint, const FirmwareConfig& c = test_config()) {
  if (f.dlc != 8 || as_special(f)) return false;
  const DriveCommand d = decode_command(f, c.drives[joint].ranges);
  const DriveRanges& r = c.drives[joint].ranges;
  const double kd_quantum = (r.kd_nm_s_per_rad.max - r.kd_nm_s_per_rad.min) / 4095;
  const double tau_quantum = (r.torque_nm.max - r.torque_nm.min) / 4095;
  return d.kp_nm_per_rad == 0 && std::fabs(d.kd_nm_s_per_rad - c.supervisor.damping_kd_nm_s_per_rad) <= kd_quantum &&
         std::fabs(d.torque_ff_nm) <= tau_quantum;
}

}  // namespace springbok::firmware_app::testing
