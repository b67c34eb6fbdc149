#pragma once
// The controller side of the simulator: sensor readings in, one MIT drive command
// per joint out (../shared/reference/protocols.md), held for one control tick.
#include <array>
#include <functional>
#include <vector>

#include "springbok/sim/sensors.hpp"

namespace springbok::sim {

struct Event;  // leg_sim.hpp

/// The MIT "mini-cheetah" command: the drive applies
///   tau_cmd = kp (position - q) + kd (velocity - qdot) + torque_ff
/// at the link, with q, qdot from its own encoder, every PWM cycle.
struct DriveCommand {
  double position_rad = 0;
  double velocity_rad_per_s = 0;
  double kp_nm_per_rad = 0;
  double kd_nm_s_per_rad = 0;
  double torque_ff_nm = 0;
  bool operator==(const DriveCommand&) const = default;
};
using JointCommands = std::array<DriveCommand, 2>;  ///< hip, knee

class Controller {
 public:
  virtual ~Controller() = default;
  /// Called once per tick, at the tick's time, with that tick's readings.
  virtual JointCommands step(const SensorReadings& readings) = 0;
  /// Checked after every tick: true ends the run (Termination::kControllerFinished).
  virtual bool finished() const { return false; }
  /// Ground truth for harnesses that play hardware around a controller (the bus
  /// server's fault injection at the first lift-off): every event of the run so far,
  /// before each step(). A controller under test must not look.
  virtual void observe_events(const std::vector<Event>& events_so_far) { (void)events_so_far; }
};

/// Fixed joint impedance about a fixed configuration (the dropdown tests).
class ImpedanceController final : public Controller {
 public:
  ImpedanceController(std::array<double, 2> q_ref, std::array<double, 2> kp, std::array<double, 2> kd) {
    for (int j = 0; j < 2; ++j) cmd_[j] = DriveCommand{q_ref[j], 0.0, kp[j], kd[j], 0.0};
  }
  JointCommands step(const SensorReadings&) override { return cmd_; }

 private:
  JointCommands cmd_{};
};

/// Pure feed-forward torques from a function of the tick time (kp = kd = 0).
class TorqueScheduleController final : public Controller {
 public:
  explicit TorqueScheduleController(std::function<std::array<double, 2>(double)> torque_at) : f_(std::move(torque_at)) {}
  JointCommands step(const SensorReadings& r) override {
    const auto tau = f_(r.time_s);
    JointCommands c{};
    for (int j = 0; j < 2; ++j) c[j].torque_ff_nm = tau[j];
    return c;
  }

 private:
  std::function<std::array<double, 2>(double)> f_;
};

}  // namespace springbok::sim
