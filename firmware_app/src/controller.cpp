#include "springbok/firmware_app/controller.hpp"

#include <algorithm>
#include <cmath>

#include "springbok/firmware_app/mit_codec.hpp"
#include "springbok/model/actuator.hpp"

namespace springbok::firmware_app {

RunEnd close_run_logs(LogWriter& log, int run_exit_code) {
  RunEnd end{run_exit_code, {}};
  try {
    log.close();
  } catch (const std::runtime_error& e) {
    end.log_error = e.what();
    if (run_exit_code == exit_code::kOk) end.exit_code = exit_code::kLogWriteFailed;
  }
  return end;
}

void LatenessHistogram::add(std::int64_t late_ns) {
  const std::int64_t us = late_ns <= 0 ? 0 : late_ns / 1000;
  ++bins_[static_cast<std::size_t>(std::min<std::int64_t>(us, kBins))];
  ++count_;
  max_ns_ = std::max(max_ns_, late_ns);
}

double LatenessHistogram::quantile_us(double q) const {
  if (count_ == 0) return 0;
  const double target = q * static_cast<double>(count_);
  std::uint64_t seen = 0;
  for (int i = 0; i <= kBins; ++i) {
    seen += bins_[static_cast<std::size_t>(i)];
    if (static_cast<double>(seen) >= target) return i + 1.0;
  }
  return kBins + 1.0;
}

namespace {
std::array<JointLimits, 2> limits_of(const model::Model& m) {
  std::array<JointLimits, 2> out;
  for (int j = 0; j < 2; ++j) out[j] = {m.config.joints[j].position_min_rad, m.config.joints[j].position_max_rad};
  return out;
}
DriveCommand to_drive(const fsm::JointCommand& c) {
  return {c.position_rad, c.velocity_rad_per_s, c.kp_nm_per_rad, c.kd_nm_s_per_rad, c.torque_ff_nm};
}
}  // namespace

fsm::JointCommand Controller::damping_command(const SupervisorConfig& s) {
  fsm::JointCommand c;
  c.kd_nm_s_per_rad = s.damping_kd_nm_s_per_rad;
  return c;
}

Controller::Controller(const FirmwareConfig& config, const model::Model& model, Transport& transport, TickStepper& stepper,
                       int jumps, LogWriter* log, std::int64_t log_epoch_us)
    : config_(config),
      model_(model),
      transport_(transport),
      stepper_(stepper),
      log_(log),
      jumps_(jumps),
      epoch_us_(log_epoch_us),
      period_s_(1.0 / config.loop.rate_hz),
      supervisor_(config.supervisor, limits_of(model), 1.0 / config.loop.rate_hz) {}

void Controller::send_frame(const CanFrame& f, std::int64_t log_us) {
  if (!transport_.send(f)) ++stats_.send_failures;
  if (log_) log_->push_frame(FrameRecord{log_us, f, false, 0});
}

std::size_t Controller::drain(std::int64_t log_us) {
  std::size_t total = 0;
  while (true) {
    const std::size_t n = transport_.receive(rx_);
    total += n;
    for (std::size_t i = 0; i < n; ++i) {
      const RxFrame& item = rx_[i];
      if (log_) log_->push_frame(FrameRecord{log_us, item.frame, item.is_error, item.error_classes});
      if (item.is_error) {
        supervisor_.on_bus_error(item.error_classes, tick_);
        continue;
      }
      if (item.frame.id != config_.host_id || item.frame.dlc < 1) {
        ++stats_.unknown_frames;
        continue;
      }
      int j = -1;
      for (int k = 0; k < 2; ++k)
        if (config_.drives[k].id == item.frame.data[0]) j = k;
      if (j < 0) {
        ++stats_.unknown_frames;
        continue;
      }
      const auto reply = decode_reply(item.frame, config_.drives[j].ranges);
      if (!reply) {
        ++stats_.malformed_replies;
        supervisor_.on_reply(j, NAN, NAN, tick_);  // a drive that answers garbage is out of range
        continue;
      }
      fsm::JointReading& r = inputs_.joints[j];
      r.position_rad = reply->position_rad;
      r.velocity_rad_per_s = reply->velocity_rad_per_s;
      r.current_a = model::current_from_reported_torque_a(model_, j, reply->torque_nm);
      r.fresh = true;
      awaiting_reply_[j] = false;
      missing_[j] = false;
      if (mode_ == ControlMode::kExit) exit_acked_[j] = true;
      if (reply->has_bus_voltage) {
        have_voltage_[j] = true;
        voltage_v_[j] = reply->bus_voltage_v;
      }
      supervisor_.on_reply(j, reply->position_rad, reply->velocity_rad_per_s, tick_);
    }
    if (n < rx_.size()) return total;
  }
}

void Controller::read_bus(std::int64_t log_us) {
  for (auto& j : inputs_.joints) j.fresh = false;
  drain(log_us);
  if (reply_wait_us_ > 0) {
    // Lock-step: wait for the replies to the last commands, except from a drive that
    // already missed one (it is not waited for again until it answers, so a silent
    // drive costs one wait, and the supervisor still counts its silence in ticks).
    // Only empty polls count against the budget: no clock needed.
    std::int64_t waited_us = 0;
    constexpr std::int64_t kPollUs = 1000;
    while (waited_us < reply_wait_us_) {
      bool need = false;
      for (int j = 0; j < 2; ++j) need = need || (awaiting_reply_[j] && !missing_[j]);
      if (!need) break;
      const bool readable = transport_.wait_readable(kPollUs);
      if (drain(log_us) == 0 || !readable) waited_us += kPollUs;
    }
    for (int j = 0; j < 2; ++j)
      if (awaiting_reply_[j]) missing_[j] = true;
  }
  for (int j = 0; j < 2; ++j)
    if (awaiting_reply_[j]) ++stats_.late_replies;
}

fsm::Request Controller::sequence() {
  if (mode_ != ControlMode::kRun) return fsm::Request::kStop;
  const bool jumps_done = jumps_ > 0 && last_out_.jumps_completed >= static_cast<std::uint32_t>(jumps_);
  if ((stop_requested_ || jumps_done) && !stopping_) {
    stopping_ = true;
    stop_tick_ = tick_;
  }
  if (stopping_) return fsm::Request::kStop;
  if (last_out_.phase == fsm::Phase::kPassive) return fsm::Request::kStart;
  if (last_out_.phase == fsm::Phase::kStance && jumps_ > 0) return fsm::Request::kJump;
  return fsm::Request::kNone;
}

void Controller::enter(ControlMode m, int code) {
  mode_ = m;
  mode_tick_ = tick_;
  resting_ = false;
  if (exit_code_ == exit_code::kOk) exit_code_ = code;
}

void Controller::tick(const TickTime& t) {
  if (mode_ == ControlMode::kDone) return;
  const std::int64_t log_us = epoch_us_ + t.now_ns / 1000;
  ++stats_.ticks;
  stats_.lateness.add(t.late_ns);
  const bool missed = static_cast<double>(t.late_ns) > config_.supervisor.deadline_late_s * 1e9;
  if (missed) ++stats_.overruns;

  read_bus(log_us);
  inputs_.time_s = static_cast<double>(tick_) * period_s_;
  bool has_voltage = false;
  double bus_v = model_.config.battery.nominal_voltage_v;
  if (config_.drives_report_bus_voltage) {
    bus_v = 0;
    for (int j = 0; j < 2; ++j)
      if (have_voltage_[j]) {
        has_voltage = true;
        bus_v = std::max(bus_v, voltage_v_[j]);
      }
  }
  inputs_.bus_voltage_v = bus_v;
  inputs_.request = sequence();
  supervisor_.check_tick(tick_, missed, has_voltage, bus_v);

  const fsm::Outputs& out = stepper_.step(inputs_);
  last_out_ = out;
  supervisor_.check_commands(out, tick_);

  // The way out. Every exit from kRun goes through the damped state (or, after the
  // executive's own stop reached Passive, straight to exit motor mode).
  if (mode_ == ControlMode::kRun) {
    if (supervisor_.latched())
      enter(ControlMode::kDamp, exit_code::kSupervisorFault);
    else if (out.phase == fsm::Phase::kFault) {
      enter(ControlMode::kDamp, exit_code::kExecutiveFault);
      executive_damps_ = true;  // tier 1 holds its own damped state; tier 2 overrides only on its trips
    }
    else if (stopping_ && out.phase == fsm::Phase::kPassive)
      enter(ControlMode::kExit, exit_code::kOk);
    else if (stopping_ && static_cast<double>(tick_ - stop_tick_) * period_s_ > config_.supervisor.stop_timeout_s)
      enter(ControlMode::kDamp, exit_code::kOk);  // the executive did not come to Passive: damp and leave
  } else if (mode_ == ControlMode::kDamp) {
    if (supervisor_.latched() && exit_code_ == exit_code::kOk) exit_code_ = exit_code::kSupervisorFault;
    bool at_rest = true;
    for (const auto& j : inputs_.joints)
      at_rest = at_rest && j.fresh && std::fabs(j.velocity_rad_per_s) < config_.supervisor.rest_velocity_rad_per_s;
    if (at_rest && !resting_) rest_since_ = tick_;
    resting_ = at_rest;
    const bool rested = resting_ && static_cast<double>(tick_ - rest_since_ + 1) * period_s_ >= config_.supervisor.rest_duration_s;
    const bool timed_out = static_cast<double>(tick_ - mode_tick_) * period_s_ >= config_.supervisor.shutdown_timeout_s;
    if (rested || timed_out) enter(ControlMode::kExit, exit_code::kOk);
  } else if (mode_ == ControlMode::kExit) {
    // Wait for both drives to acknowledge (a silent one cannot): at most 20 ticks.
    if ((exit_acked_[0] && exit_acked_[1]) || tick_ - mode_tick_ >= 20) mode_ = ControlMode::kDone;
  }

  switch (mode_) {
    case ControlMode::kRun:
      for (int j = 0; j < 2; ++j) {
        send_frame(encode_command(config_.drives[j].id, to_drive(out.joints[j]), config_.drives[j].ranges), log_us);
        awaiting_reply_[j] = true;
      }
      break;
    case ControlMode::kDamp: {
      const bool own = !executive_damps_ || supervisor_.latched() || stop_requested_;
      const DriveCommand d = to_drive(damping_command(config_.supervisor));
      for (int j = 0; j < 2; ++j) {
        send_frame(encode_command(config_.drives[j].id, own ? d : to_drive(out.joints[j]), config_.drives[j].ranges), log_us);
        awaiting_reply_[j] = true;
        if (own) ++stats_.damping_frames;
      }
      break;
    }
    case ControlMode::kExit:
      if (mode_tick_ == tick_) {
        for (int j = 0; j < 2; ++j) {
          send_frame(special_frame(config_.drives[j].id, SpecialCommand::kExitMotorMode), log_us);
          awaiting_reply_[j] = true;
          exit_acked_[j] = false;
        }
      }
      break;
    case ControlMode::kDone: break;
  }

  if (log_) {
    TickRecord r;
    r.tick = tick_;
    r.inputs = inputs_;
    r.outputs = out;
    r.supervisor_trips = supervisor_.trips();
    r.mode = mode_;
    r.late_ns = t.late_ns;
    r.compute_ns = t.compute_ns;
    log_->push_tick(r);
  }
  ++tick_;
}

}  // namespace springbok::firmware_app
