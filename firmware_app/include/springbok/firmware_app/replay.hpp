#pragma once
// Replay of a run's logs: the CSV's logged inputs re-run through an executive, its
// outputs compared bit for bit with the logged ones; and a candump log decoded frame by
// frame into drive commands, replies and bus errors.
#include <cstdint>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "springbok/firmware_app/controller.hpp"
#include "springbok/firmware_app/firmware_config.hpp"
#include "springbok/firmware_app/run_log.hpp"

namespace springbok::firmware_app {

struct CsvLog {
  std::map<std::string, std::string> meta;  ///< the `# key: value` lines
  std::vector<TickRecord> rows;
  /// The end record's D: tick records the writer's ring dropped. Non-zero with no gap in
  /// `rows`, the dropped ticks were the run's last: the rows replay, but the run is not
  /// verified (firmware_app replay says "incomplete", exit 2).
  std::uint64_t dropped_tick_records = 0;
};
/// Reads a run's CSV, its columns by the header's names (any order); throws
/// std::runtime_error naming the file, line and column, and on a header without a
/// column this firmware_app needs (a log of an older one) naming the missing columns.
/// A log is refused unless complete: every line ends with a line end, the ticks
/// run 0, 1, 2, ... (a gap names its line and the missing ticks), and it ends with the
/// writer's end record (kEndRecordPrefix) counting its rows. A gap is refused even when
/// the end record counts dropped records (the replay cannot run past it); dropped records
/// after the last row read, counted in dropped_tick_records.
CsvLog read_csv_log(const std::string& path);

/// Empty when every field is bit-identical (NaN equals NaN), else the first that is not,
/// "name: logged X, replayed Y" with both printed to 17 digits.
std::string compare_outputs(const fsm::Outputs& logged, const fsm::Outputs& replayed);

struct ReplayResult {
  std::uint64_t ticks = 0;
  bool identical = true;
  std::uint64_t first_differing_tick = 0;
  std::string difference;
};
ReplayResult replay_ticks(const std::vector<TickRecord>& rows, TickStepper& stepper);

struct CandumpSummary {
  std::uint64_t lines = 0, commands = 0, replies = 0, special = 0, errors = 0, other = 0;
};
/// Decodes each line of a candump log to `out` with the drives and ranges of `config`;
/// throws std::runtime_error naming the file and line of the first malformed line or of
/// a last line cut short (no line end).
CandumpSummary decode_candump_log(const std::string& path, const FirmwareConfig& config, std::ostream& out);

}  // namespace springbok::firmware_app
