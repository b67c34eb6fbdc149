// Start-up over the loopback bus (probe, positions, motor mode only after every check),
// and the run logs: nothing dropped at 1 kHz, every frame in the candump log, the CSV
// replaying bit for bit, and a changed row found at its tick.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "fake_drives.hpp"
#include "springbok/firmware_app/replay.hpp"
#include "springbok/firmware_app/startup.hpp"

namespace springbok::firmware_app {
namespace {

using testing::FakeDrives;
using testing::test_config;

struct StartRig {
  LoopbackTransport bus;
  FakeDrives drives{bus};
  std::int64_t clock_us = 0;
  std::vector<FrameRecord> logged;
  StartRig() {
    bus.set_peer([this] {
      clock_us += 1000;  // each wait is a millisecond of the fake clock
      drives.service(0);
    });
  }
  StartupReport start() {
    return start_drives(bus, test_config(), testing::test_model().config, [this](const FrameRecord& r) { logged.push_back(r); },
                        [this] { return clock_us; });
  }
  int motor_mode_frames() const {
    int n = 0;
    for (const auto& s : drives.sent)
      if (as_special(s.frame) == SpecialCommand::kEnterMotorMode) ++n;
    return n;
  }
};

TEST(Startup, ProbesReadsPositionsThenEntersMotorMode) {
  StartRig rig;
  rig.drives.drive[0].position_rad = -0.5;
  rig.drives.drive[1].position_rad = 1.25;
  const StartupReport r = rig.start();
  EXPECT_NEAR(r.probe[0].position_rad, -0.5, 25.0 / 65535);
  EXPECT_NEAR(r.probe[1].position_rad, 1.25, 25.0 / 65535);
  EXPECT_TRUE(rig.drives.drive[0].motor_mode && rig.drives.drive[1].motor_mode);
  // The first frames were zero-gain probes, motor mode came after both answered.
  ASSERT_GE(rig.drives.sent.size(), 4u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_FALSE(as_special(rig.drives.sent[i].frame));
    const DriveCommand c = decode_command(rig.drives.sent[i].frame, test_config().drives[i].ranges);
    EXPECT_EQ(c.kp_nm_per_rad, 0.0);
    EXPECT_EQ(c.kd_nm_s_per_rad, 0.0);
  }
  EXPECT_EQ(rig.motor_mode_frames(), 2);
  EXPECT_EQ(rig.logged.size(), 8u);  // 2 probes + 2 replies + 2 enter + 2 replies
}

TEST(Startup, ASilentDriveIsNamedAndNothingIsEnabled) {
  StartRig rig;
  rig.drives.drive[1].silent = true;
  try {
    rig.start();
    FAIL() << "expected a StartupError";
  } catch (const StartupError& e) {
    EXPECT_NE(std::string(e.what()).find("knee (id 2) did not reply to 5 probes"), std::string::npos) << e.what();
  }
  EXPECT_EQ(rig.motor_mode_frames(), 0);
}

TEST(Startup, APositionOutsideTheJointLimitsIsRefusedBeforeMotorMode) {
  StartRig rig;
  rig.drives.drive[0].position_rad = 3.0;  // hip limits [-2.4, 2.4]
  try {
    rig.start();
    FAIL() << "expected a StartupError";
  } catch (const StartupError& e) {
    EXPECT_NE(std::string(e.what()).find("hip reports 2.99"), std::string::npos) << e.what();
  }
  EXPECT_EQ(rig.motor_mode_frames(), 0);
}

TEST(Startup, BusOffIsReported) {
  StartRig rig;
  rig.bus.inject_error(bus_error::kBusOff);
  try {
    rig.start();
    FAIL() << "expected a StartupError";
  } catch (const StartupError& e) {
    EXPECT_NE(std::string(e.what()).find("bus is off"), std::string::npos) << e.what();
  }
  EXPECT_EQ(rig.motor_mode_frames(), 0);
}

std::string temp_dir() {
  char tmpl[] = "/tmp/springbok_fw_test_XXXXXX";
  const char* d = mkdtemp(tmpl);
  return d ? d : "/tmp";
}

std::vector<std::string> lines_of_text(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(RunLog, RowsRoundTripExactly) {
  TickRecord r;
  r.tick = 12345;
  r.inputs.time_s = 0.1 + 0.2;  // not representable in few digits
  r.inputs.joints[0] = {-1.0 / 3.0, 2.5e-300, -0.0, true};
  r.inputs.bus_voltage_v = 51.2;
  r.inputs.request = fsm::Request::kJump;
  r.outputs.joints[1].torque_ff_nm = 1e-17;
  r.outputs.phase = fsm::Phase::kBraking;
  r.outputs.fault = fsm::FaultCode::kBusOverVoltage;
  r.outputs.jumps_completed = 7;
  r.outputs.contact = false;
  r.outputs.regen_energy_j = 123.456789012345678;
  // The counters all different, so two swapped columns cannot pass.
  r.outputs.jump_index = 11;
  r.outputs.thrust_aborts = 2;
  r.outputs.foot_hops = 5;
  r.outputs.foot_placement_timeouts = 1;
  r.supervisor_trips = trip::kBusOff;
  r.mode = ControlMode::kDamp;
  r.late_ns = -5;
  char buf[1024];
  const std::size_t n = format_csv_row(r, buf, sizeof buf);
  ASSERT_GT(n, 0u);
  TickRecord back;
  std::string why;
  ASSERT_TRUE(parse_csv_row(std::string(buf, n), back, &why)) << why;
  EXPECT_EQ(std::memcmp(&back.inputs.time_s, &r.inputs.time_s, sizeof(double)), 0);
  EXPECT_TRUE(compare_outputs(r.outputs, back.outputs).empty()) << compare_outputs(r.outputs, back.outputs);
  EXPECT_EQ(back.outputs.foot_hops, 5u);
  fsm::Outputs other = r.outputs;
  other.foot_placement_timeouts = 0;
  EXPECT_NE(compare_outputs(r.outputs, other).find("foot_placement_timeouts"), std::string::npos);
  EXPECT_EQ(back.inputs.request, fsm::Request::kJump);
  EXPECT_EQ(back.inputs.joints[0].velocity_rad_per_s, 2.5e-300);
  EXPECT_TRUE(std::signbit(back.inputs.joints[0].current_a));
  EXPECT_EQ(back.mode, ControlMode::kDamp);
  EXPECT_EQ(back.late_ns, -5);
  // A row that does not fit is refused, not cut.
  EXPECT_EQ(format_csv_row(r, buf, 40), 0u);
}

TEST(RunLog, TwoJumpRunLogsEveryTickAndFrameAndReplaysBitIdentical) {
  const std::string dir = temp_dir();
  const RunLogPaths paths = run_log_paths(dir, "test");
  std::uint64_t ticks = 0, frames = 0, dropped = 0;
  {
    LogWriter log(paths, "can0", {"springbok firmware_app run log", "thrust_table: scripted"});
    testing::Rig rig(2, &log);
    rig.run(20000);
    ASSERT_TRUE(rig.ctrl.done());
    log.close();
    ticks = rig.ctrl.stats().ticks;
    frames = rig.bus.counters().frames_sent + rig.bus.counters().frames_received;
    dropped = log.dropped();
  }
  EXPECT_EQ(dropped, 0u);
  const CsvLog csv = read_csv_log(paths.csv);
  EXPECT_EQ(csv.meta.at("thrust_table"), "scripted");
  ASSERT_EQ(csv.rows.size(), ticks);
  EXPECT_EQ(csv.rows.back().outputs.jumps_completed, 2u);
  EXPECT_EQ(lines_of(paths.candump).size(), frames);

  testing::ScriptedExecutive fresh;
  const ReplayResult same = replay_ticks(csv.rows, fresh);
  EXPECT_TRUE(same.identical) << same.difference;
  EXPECT_EQ(same.ticks, ticks);

  // One input changed by 1e-9 rad (far below the encoder's 3.8e-4 rad quantum): the
  // replay finds the tick.
  std::vector<TickRecord> changed = csv.rows;
  changed[700].inputs.joints[0].position_rad += 1e-9;
  testing::ScriptedExecutive again;
  const ReplayResult diff = replay_ticks(changed, again);
  EXPECT_FALSE(diff.identical);
  EXPECT_EQ(diff.first_differing_tick, 700u);
  EXPECT_NE(diff.difference.find("base_height_m"), std::string::npos) << diff.difference;

  // The frame log decodes: commands, replies and the final exit-motor-mode frames.
  std::ostringstream decoded;
  const CandumpSummary s = decode_candump_log(paths.candump, test_config(), decoded);
  EXPECT_EQ(s.lines, frames);
  EXPECT_EQ(s.special, 2u);
  EXPECT_EQ(s.other, 0u);
  EXPECT_EQ(s.commands + s.special, s.replies);  // every frame answered by the fake drives
  EXPECT_NE(decoded.str().find("-> knee EXIT-MOTOR-MODE"), std::string::npos);
  std::remove(paths.csv.c_str());
  std::remove(paths.candump.c_str());
  rmdir(dir.c_str());
}

TEST(RunLog, ErrorFramesAreLoggedInCandumpForm) {
  const std::string line = format_candump_error_line(1500000, "can0", bus_error::kBusOff);
  EXPECT_EQ(line, "(1.500000) can0 20000040#0000000000000000");
  const auto p = parse_candump_line(line);
  ASSERT_TRUE(p);
  EXPECT_TRUE(p->is_error);
  EXPECT_EQ(p->error_classes, bus_error::kBusOff);
}

TEST(RunLog, AForeignFileIsRefusedNamingTheLine) {
  const std::string dir = temp_dir();
  const std::string path = dir + "/bad.csv";
  {
    std::ofstream(path) << "# x: y\n" << csv_header() << "\n1,2,3\n";
  }
  try {
    read_csv_log(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:3: expected"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
  rmdir(dir.c_str());
}

// A log written by this firmware_app with its columns edited as `edit(line, our_header,
// is_header)` says, on the header and each of two rows alike: how another version's looks.
std::vector<std::string> columns_of(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) out.push_back(c);
  return out;
}
// Two rows (ticks 0 and 1, else `r`) and the end record.
template <class Edit>
void write_edited_log(const std::string& path, TickRecord r, Edit edit) {
  const std::vector<std::string> header = columns_of(csv_header());
  std::vector<std::string> h = header;
  edit(h, header, true);
  std::vector<std::vector<std::string>> lines = {h};
  for (std::uint64_t tick : {0, 1}) {
    r.tick = tick;
    char buf[1024];
    const std::size_t n = format_csv_row(r, buf, sizeof buf);
    ASSERT_GT(n, 0u);
    std::string row(buf, n);
    row.pop_back();  // the newline
    std::vector<std::string> cells = columns_of(row);
    ASSERT_EQ(cells.size(), header.size());
    edit(cells, header, false);
    lines.push_back(cells);
  }
  std::ofstream f(path);
  f << "# x: y\n";
  for (const auto& line : lines) {
    for (std::size_t i = 0; i < line.size(); ++i) f << (i ? "," : "") << line[i];
    f << "\n";
  }
  f << kEndRecordPrefix << "2 ticks written, 0 tick records dropped\n";
}
std::size_t column_index(const std::vector<std::string>& header, const char* name) {
  return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
}

TickRecord counters_record() {
  TickRecord r;
  r.tick = 7;
  r.outputs.phase = fsm::Phase::kRecover;
  r.outputs.jump_index = 11;  // the counters all different: a swap shows
  r.outputs.thrust_aborts = 2;
  r.outputs.foot_hops = 5;
  r.outputs.foot_placement_timeouts = 1;
  return r;
}

// A log of the firmware_app before the foot-hop counters: refused naming the file, the
// header's line, the missing column (only it) and that the log is an older firmware_app's.
TEST(RunLog, AnOldLogWithoutAColumnIsRefusedNamingIt) {
  const std::string dir = temp_dir();
  const std::string path = dir + "/old.csv";
  write_edited_log(path, counters_record(), [](std::vector<std::string>& line, const std::vector<std::string>& header, bool) {
    line.erase(line.begin() + static_cast<long>(column_index(header, "foot_hops")));
  });
  try {
    read_csv_log(path);
    ADD_FAILURE() << "an old log was read";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("old.csv:2:"), std::string::npos) << m;
    EXPECT_NE(m.find("foot_hops"), std::string::npos) << m;
    EXPECT_EQ(m.find("foot_placement_timeouts"), std::string::npos) << "only the missing column: " << m;
    EXPECT_NE(m.find("older firmware_app"), std::string::npos) << m;
  }
  // A column this firmware_app does not know: a newer one's log.
  write_edited_log(path, counters_record(), [](std::vector<std::string>& line, const std::vector<std::string>&, bool is_header) {
    line.push_back(is_header ? "new_counter" : "3");
  });
  try {
    read_csv_log(path);
    ADD_FAILURE() << "a log with an unknown column was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("new_counter"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("newer firmware_app"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
  rmdir(dir.c_str());
}

// Columns are found by name: a log with two counter columns (and their cells) swapped
// reads back the same record as the one in our order.
TEST(RunLog, ColumnsAreReadByName) {
  const std::string dir = temp_dir();
  const std::string path = dir + "/swapped.csv";
  const TickRecord r = counters_record();
  write_edited_log(path, r, [](std::vector<std::string>& line, const std::vector<std::string>& header, bool) {
    std::swap(line[column_index(header, "thrust_aborts")], line[column_index(header, "foot_hops")]);
  });
  const CsvLog log = read_csv_log(path);
  ASSERT_EQ(log.rows.size(), 2u);
  EXPECT_EQ(log.meta.at("x"), "y");
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const TickRecord& back = log.rows[i];
    EXPECT_TRUE(compare_outputs(r.outputs, back.outputs).empty()) << compare_outputs(r.outputs, back.outputs);
    EXPECT_EQ(back.outputs.thrust_aborts, 2u);
    EXPECT_EQ(back.outputs.foot_hops, 5u);
    EXPECT_EQ(back.tick, i);
  }
  std::remove(path.c_str());
  rmdir(dir.c_str());
}

// A log of `ticks` rows through the writer (so with its end record), as text.
std::string written_log(std::uint64_t ticks) {
  const std::string dir = temp_dir();
  const RunLogPaths paths = run_log_paths(dir, "complete");
  {
    LogWriter log(paths, "can0", {"springbok firmware_app run log"});
    for (std::uint64_t t = 0; t < ticks; ++t) {
      TickRecord r = counters_record();
      r.tick = t;
      r.inputs.time_s = static_cast<double>(t) * 0.001;
      log.push_tick(r);
    }
    log.close();
  }
  std::ifstream in(paths.csv);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::remove(paths.csv.c_str());
  std::remove(paths.candump.c_str());
  rmdir(dir.c_str());
  return text;
}

// `text` written to a file and read: the error, or "" when it reads.
std::string read_error(const std::string& text, std::size_t* rows = nullptr) {
  const std::string dir = temp_dir();
  const std::string path = dir + "/log.csv";
  std::ofstream(path) << text;
  std::string error;
  try {
    const CsvLog log = read_csv_log(path);
    if (rows) *rows = log.rows.size();
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  std::remove(path.c_str());
  rmdir(dir.c_str());
  return error;
}

// Line `n` (1-based) of `text` removed / replaced.
std::string without_line(const std::string& text, int n, const std::string& instead = "") {
  std::istringstream in(text);
  std::string out;
  int i = 0;
  for (std::string l; std::getline(in, l);) {
    if (++i == n) {
      if (!instead.empty()) out += instead + "\n";
    } else {
      out += l + "\n";
    }
  }
  return out;
}

// The audit's truncated and edited logs: each is a format error naming what is wrong,
// never "bit-identical". The written log: 1 meta line, the header, rows 3..12 (ticks
// 0..9), the end record on line 13.
TEST(RunLog, TruncatedOrGappedLogsAreRefusedNamingTheLine) {
  const std::string full = written_log(10);
  std::size_t rows = 0;
  EXPECT_EQ(read_error(full, &rows), "");
  EXPECT_EQ(rows, 10u);
  EXPECT_EQ(lines_of_text(full).back(), std::string(kEndRecordPrefix) + "10 ticks written, 0 tick records dropped");

  // Cut at a line end (head -N): no end record.
  std::string m = read_error(full.substr(0, full.rfind(kEndRecordPrefix)));
  EXPECT_NE(m.find("no end record"), std::string::npos) << m;
  EXPECT_NE(m.find("truncated"), std::string::npos) << m;
  // Cut inside the last field of a row (its compute_ns would read short).
  const std::size_t row_end = full.rfind(kEndRecordPrefix) - 1;  // the last row's newline
  m = read_error(full.substr(0, row_end - 1));
  EXPECT_NE(m.find("log.csv:12: the line has no line end"), std::string::npos) << m;
  // A row deleted: the gap, its line and the missing tick.
  m = read_error(without_line(full, 7));  // tick 4
  EXPECT_NE(m.find("log.csv:7: tick 5 follows tick 3: tick 4 is missing"), std::string::npos) << m;
  m = read_error(without_line(without_line(full, 7), 7));
  EXPECT_NE(m.find("tick 6 follows tick 3: tick 4 to 5 are missing"), std::string::npos) << m;
  // The first row deleted: the replay would start mid-run.
  m = read_error(without_line(full, 3));
  EXPECT_NE(m.find("log.csv:3: tick 1 is the first row: tick 0 is missing"), std::string::npos) << m;
  // A row repeated.
  m = read_error(without_line(full, 8, lines_of_text(full)[6]));
  EXPECT_NE(m.find("log.csv:8: tick 4 after tick 4: expected tick 5"), std::string::npos) << m;
  // The last row deleted: the end record's count.
  m = read_error(without_line(full, 12));
  EXPECT_NE(m.find("log.csv:12: the end record counts 10 ticks written, the log has 9 rows"), std::string::npos) << m;
  // Anything after the end record.
  m = read_error(full + lines_of_text(full)[11] + "\n");
  EXPECT_NE(m.find("log.csv:14: a line after the end record of line 13"), std::string::npos) << m;
  // A header and no rows (a start-up failure's log) reads, with 0 rows: the CLI says
  // "nothing to replay" (FirmwareBinary.ReplayOfALogWithoutTicksVerifiesNothing).
  EXPECT_EQ(read_error(written_log(0), &rows), "");
  EXPECT_EQ(rows, 0u);
}

// Logs on a device whose writes fail (/dev/full: ENOSPC, unprivileged): the run's own
// result survives. A fault or start-up failure keeps its code (3/4/5), a clean run exits
// kLogWriteFailed; either way the writer's error is returned for the report.
TEST(RunLog, ALogThatCannotBeWrittenKeepsTheRunsOwnExitCode) {
  for (const int code : {exit_code::kOk, exit_code::kSupervisorFault, exit_code::kExecutiveFault, exit_code::kStartupFailed}) {
    LogWriter log(RunLogPaths{"/dev/full", "/dev/full"}, "can0", {"springbok firmware_app run log"});
    for (std::uint64_t t = 0; t < 100; ++t) {  // ~40 kB of rows: more than a stdio buffer
      TickRecord r;
      r.tick = t;
      log.push_tick(r);
    }
    const RunEnd end = close_run_logs(log, code);
    EXPECT_EQ(end.exit_code, code == exit_code::kOk ? exit_code::kLogWriteFailed : code);
    EXPECT_NE(end.log_error.find("writing the run logs /dev/full"), std::string::npos) << end.log_error;
  }
  // Written logs: the run's code, no error.
  const std::string dir = temp_dir();
  const RunLogPaths paths = run_log_paths(dir, "ok");
  {
    LogWriter log(paths, "can0", {});
    const RunEnd end = close_run_logs(log, exit_code::kExecutiveFault);
    EXPECT_EQ(end.exit_code, exit_code::kExecutiveFault);
    EXPECT_EQ(end.log_error, "");
  }
  std::remove(paths.csv.c_str());
  std::remove(paths.candump.c_str());
  rmdir(dir.c_str());
}

// The writer never writes a non-finite input (ticks, decoded replies, bus voltage) nor a
// literal that overflows: such a row is a format error, not a difference.
TEST(RunLog, NonFiniteInputsAndOverflowingLiteralsAreFormatErrors) {
  const std::string full = written_log(3);
  const std::vector<std::string> lines = lines_of_text(full);
  const std::vector<std::string> header = columns_of(lines[1]);
  auto with_cell = [&](const char* column, const std::string& value) {
    std::vector<std::string> cells = columns_of(lines[3]);  // tick 1
    cells[column_index(header, column)] = value;
    std::string row;
    for (std::size_t i = 0; i < cells.size(); ++i) row += (i ? "," : "") + cells[i];
    return read_error(without_line(full, 4, row));
  };
  for (const char* v : {"nan", "inf", "-inf", "1e400"}) {
    std::string m = with_cell("time_s", v);
    EXPECT_NE(m.find("log.csv:4: column time_s: expected a finite number"), std::string::npos) << v << ": " << m;
    m = with_cell("knee_v_rad_per_s", v);
    EXPECT_NE(m.find("log.csv:4: columns knee_*: expected finite numbers"), std::string::npos) << v << ": " << m;
    m = with_cell("bus_voltage_v", v);
    EXPECT_NE(m.find("column bus_voltage_v: expected a finite number"), std::string::npos) << v << ": " << m;
  }
  // An output's nan is the executive's own (written as such); 1e400 was never written.
  EXPECT_EQ(with_cell("base_height_m", "nan"), "");
  const std::string m = with_cell("base_height_m", "1e400");
  EXPECT_NE(m.find("column base_height_m: expected a number"), std::string::npos) << m;
  // The smallest subnormal round-trips (strtod's ERANGE on underflow is not an error).
  EXPECT_EQ(with_cell("hip_q_rad", "4.9406564584124654e-324"), "");
}

}  // namespace
}  // namespace springbok::firmware_app
