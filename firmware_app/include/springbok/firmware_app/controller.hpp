#pragma once
// The loop's core, one call a tick and no clock of its own (the real-time runner, or a
// test's fake clock, says what time it is): read the drives' replies, build the
// executive's Inputs, step it, let the tier-2 supervisor judge, send the commands.
// It also sequences the run (start, N jumps, stop) and the way out (damped landing,
// exit motor mode). Preallocated: nothing here allocates after construction.
#include <array>
#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "springbok/firmware_app/firmware_config.hpp"
#include "springbok/firmware_app/run_log.hpp"
#include "springbok/firmware_app/supervisor.hpp"
#include "springbok/firmware_app/transport.hpp"
#include "springbok/fsm/executive_io.hpp"
#include "springbok/model/leg_model.hpp"

namespace springbok::firmware_app {

/// What the controller steps; the firmware wraps fsm::Executive, tests script one.
class TickStepper {
 public:
  virtual ~TickStepper() = default;
  virtual const fsm::Outputs& step(const fsm::Inputs& inputs) = 0;
};

/// Exit codes of the firmware binary (docs/firmware.md).
namespace exit_code {
inline constexpr int kOk = 0;               ///< N jumps done, or stopped by SIGINT/SIGTERM
inline constexpr int kInternal = 1;
inline constexpr int kUsage = 2;            ///< flags or config
inline constexpr int kSupervisorFault = 3;  ///< tier 2 latched (damped, then exited motor mode)
inline constexpr int kExecutiveFault = 4;   ///< the executive latched kFault
inline constexpr int kStartupFailed = 5;    ///< bus, drives or their positions refused at start-up
inline constexpr int kLogWriteFailed = 6;   ///< the run ended cleanly but its logs could not be written
inline constexpr int kBusFailed = 7;        ///< the bus could not be opened (interface, socketcand server); nothing enabled
}  // namespace exit_code

/// A run's end: its logs closed (LogWriter::close) and its exit code.
struct RunEnd {
  int exit_code = exit_code::kOk;
  std::string log_error;  ///< the writer's message; empty when the logs were written
};
/// Closes the run's logs. A log that cannot be written does not hide the run's own
/// result: a fault or start-up code (3, 4, 5) stays the exit code; a clean run's (0)
/// becomes kLogWriteFailed, since its record is lost.
RunEnd close_run_logs(LogWriter& log, int run_exit_code);

/// Jitter: lateness of tick starts in 1 us bins up to 5 ms (+ one overflow bin).
class LatenessHistogram {
 public:
  static constexpr int kBins = 5000;
  void add(std::int64_t late_ns);
  /// The q-quantile (0..1) in microseconds, the bin's upper edge; 0 with no samples.
  double quantile_us(double q) const;
  std::int64_t max_ns() const { return max_ns_; }
  std::uint64_t count() const { return count_; }

 private:
  std::array<std::uint64_t, kBins + 1> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};

struct ControllerStats {
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;         ///< ticks that started later than the supervisor's deadline_late_s
  std::uint64_t late_replies = 0;     ///< a drive's reply not in by the next tick
  std::uint64_t unknown_frames = 0;   ///< frames from no configured drive
  std::uint64_t malformed_replies = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t damping_frames = 0;   ///< damped commands sent by the supervisor's path
  LatenessHistogram lateness;
};

struct TickTime {
  std::int64_t now_ns = 0;      ///< monotonic, since the loop's start
  std::int64_t late_ns = 0;     ///< now - this tick's deadline
  std::int64_t compute_ns = 0;  ///< how long the previous tick took (0 when unmeasured)
};

class Controller {
 public:
  /// `jumps` = 0: start and stand until a stop request. `log` may be null.
  /// `log_epoch_us` is added to the loop's time in the candump log (wall clock there).
  Controller(const FirmwareConfig& config, const model::Model& model, Transport& transport, TickStepper& stepper,
             int jumps, LogWriter* log, std::int64_t log_epoch_us = 0);

  void tick(const TickTime& t);
  /// Lock-step with a simulated bus (drives that advance one tick per command set): each
  /// tick first waits up to `budget_us` for the replies to the previous commands.
  /// 0 (the default, and always on a real bus): never wait.
  void set_lockstep_reply_wait(std::int64_t budget_us) { reply_wait_us_ = budget_us; }
  /// From the signal handler's flag: the executive's controlled stop (a jump in progress
  /// lands and recovers, then the leg parks; Passive), then exit motor mode. The damped
  /// state only if the executive faults or is not in Passive by supervisor.stop_timeout_s.
  void request_stop() { stop_requested_ = true; }
  bool done() const { return mode_ == ControlMode::kDone; }
  int exit_code() const { return exit_code_; }
  ControlMode mode() const { return mode_; }
  const Supervisor& supervisor() const { return supervisor_; }
  const ControllerStats& stats() const { return stats_; }
  const fsm::Outputs& last_outputs() const { return last_out_; }
  const fsm::Inputs& last_inputs() const { return inputs_; }
  std::uint64_t tick_index() const { return tick_; }

  /// The supervisor's damping command (Kp 0, small Kd, no feed-forward).
  static fsm::JointCommand damping_command(const SupervisorConfig& s);

 private:
  void read_bus(std::int64_t log_us);
  std::size_t drain(std::int64_t log_us);  ///< everything received now; returns the count
  fsm::Request sequence();
  void enter(ControlMode m, int code);
  void send_frame(const CanFrame& f, std::int64_t log_us);

  const FirmwareConfig& config_;
  const model::Model& model_;
  Transport& transport_;
  TickStepper& stepper_;
  LogWriter* log_;
  const int jumps_;
  const std::int64_t epoch_us_;
  const double period_s_;
  Supervisor supervisor_;
  ControllerStats stats_;
  ControlMode mode_ = ControlMode::kRun;
  int exit_code_ = exit_code::kOk;
  bool stop_requested_ = false, started_ = false, stopping_ = false;
  std::uint64_t tick_ = 0;
  std::uint64_t mode_tick_ = 0;       ///< tick at which the current mode began
  std::uint64_t stop_tick_ = 0;       ///< tick at which the jump sequence asked the executive to stop
  std::uint64_t rest_since_ = 0;      ///< first tick of the current at-rest streak
  bool resting_ = false;
  bool executive_damps_ = false;  ///< in kDamp for the executive's Fault: its own (damped) commands go out
  std::array<bool, 2> awaiting_reply_{};  ///< a command went out last tick, no reply yet
  std::array<bool, 2> exit_acked_{};
  std::array<bool, 2> missing_{};         ///< lock-step: missed a reply, not waited for
  std::int64_t reply_wait_us_ = 0;
  std::array<RxFrame, 64> rx_{};
  fsm::Inputs inputs_{};
  fsm::Outputs last_out_{};
  std::array<bool, 2> have_voltage_{};
  std::array<double, 2> voltage_v_{};
};

}  // namespace springbok::firmware_app
