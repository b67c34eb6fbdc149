#pragma once
// The run's logs: one CSV row a tick (inputs, outputs, phase, fault, supervisor,
// timings; doubles as %.17g so that a replay reads back the very bits) and a candump
// log of every frame sent and received. The loop only pushes fixed-size records into
// two lock-free rings; a writer thread formats and writes them.
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "springbok/firmware_app/can_frame.hpp"
#include "springbok/firmware_app/spsc_ring.hpp"
#include "springbok/fsm/executive_io.hpp"

namespace springbok::firmware_app {

/// What the controller is doing with the drives (the CSV's `mode` column).
enum class ControlMode : std::uint8_t {
  kRun,       ///< the executive's commands go out
  kDamp,      ///< the supervisor's damping goes out (latched, fault, or stopping)
  kExit,      ///< exit-motor-mode frames sent, waiting for the replies
  kDone,
};
const char* to_string(ControlMode m);

struct TickRecord {
  std::uint64_t tick = 0;
  fsm::Inputs inputs;
  fsm::Outputs outputs;
  std::uint32_t supervisor_trips = 0;
  ControlMode mode = ControlMode::kRun;
  std::int64_t late_ns = 0;     ///< tick start after its deadline
  std::int64_t compute_ns = 0;  ///< of the previous tick (measured by the real-time runner; 0 under a fake clock)
};

struct FrameRecord {
  std::int64_t timestamp_us = 0;
  CanFrame frame;
  bool is_error = false;
  std::uint32_t error_classes = 0;
};

/// The Outputs' scalar estimates (base_height_m, ...), as the CSV logs them and the
/// replay compares them: every double of fsm::Outputs besides the joint commands.
struct OutputScalar {
  const char* name;
  double fsm::Outputs::*member;
};
std::span<const OutputScalar> output_scalars();

/// The CSV's header line (column names) and one row; row parsing for replay.
std::string csv_header();
/// Formats `r` into `out` (no allocation; returns the length, 0 if it did not fit).
std::size_t format_csv_row(const TickRecord& r, char* out, std::size_t size);
/// Parses a row written by format_csv_row; false with the reason in `error`.
bool parse_csv_row(const std::string& line, TickRecord& out, std::string* error);

/// The CSV's last line at a clean close: "# end: N ticks written, D tick records dropped".
inline constexpr const char* kEndRecordPrefix = "# end: ";

/// Files of one run: DIR/firmware_RUN.csv and DIR/firmware_RUN.log.
struct RunLogPaths {
  std::string csv, candump;
};
RunLogPaths run_log_paths(const std::string& dir, const std::string& run_name);

class LogWriter {
 public:
  /// Opens both files (throws std::runtime_error naming the path) and starts the thread.
  /// `meta` lines are written to the CSV first as `# key: value` (what replay needs).
  LogWriter(const RunLogPaths& paths, const std::string& interface_name, const std::vector<std::string>& meta,
            std::size_t tick_capacity = 8192, std::size_t frame_capacity = 32768);
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  // Loop side: never blocks; a full ring drops and counts.
  void push_tick(const TickRecord& r) { ticks_.push(r); }
  void push_frame(const FrameRecord& r) { frames_.push(r); }
  std::uint64_t dropped() const { return ticks_.dropped() + frames_.dropped(); }

  /// Drains what is queued, joins the thread, ends the CSV with its end record (unless
  /// a write failed), closes the files; throws on I/O errors.
  void close();
  const RunLogPaths& paths() const { return paths_; }

 private:
  void run();
  bool drain();
  RunLogPaths paths_;
  std::string interface_;
  SpscRing<TickRecord> ticks_;
  SpscRing<FrameRecord> frames_;
  std::FILE* csv_ = nullptr;
  std::FILE* candump_ = nullptr;
  std::atomic<bool> stop_{false};
  bool closed_ = false, io_error_ = false;
  std::uint64_t rows_written_ = 0;  ///< by the writer thread; read after it is joined
  std::thread thread_;
};

}  // namespace springbok::firmware_app
