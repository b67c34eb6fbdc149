#include "springbok/firmware_app/replay.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "springbok/firmware_app/mit_codec.hpp"
#include "springbok/firmware_app/supervisor.hpp"

namespace springbok::firmware_app {

namespace {

std::vector<std::string> split_columns(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

/// For each of this firmware's columns (csv_header()), its index in a log whose header
/// is `got`: columns are found by name, in any order. Throws naming the file, the line
/// and the columns missing (a log of an older firmware_app: columns have been added as
/// fsm::Outputs grew), unknown (a newer one) or repeated.
std::vector<std::size_t> column_sources(const std::string& where, const std::vector<std::string>& got,
                                        const std::vector<std::string>& ours) {
  std::map<std::string, std::size_t> index;
  std::vector<std::string> repeated, missing, unknown;
  for (std::size_t i = 0; i < got.size(); ++i)
    if (!index.emplace(got[i], i).second) repeated.push_back(got[i]);
  std::vector<std::size_t> source;
  for (const std::string& name : ours) {
    const auto it = index.find(name);
    if (it == index.end()) missing.push_back(name);
    else source.push_back(it->second);
  }
  // Under half of ours present: not a firmware log at all.
  if (2 * missing.size() > ours.size())
    throw std::runtime_error(where + ": expected the firmware log's header line (" + ours[0] + "," + ours[1] + "," + ours[2] +
                             ",...): not a firmware log");
  // A replay compares every output bit for bit, so a column cannot be left out.
  if (!missing.empty())
    throw std::runtime_error(where + ": the log lacks column(s) " + joined(missing) +
                             " that this firmware_app logs and replays: the log comes from an older firmware_app; "
                             "replay it with the build that wrote it");
  for (const std::string& name : got)
    if (std::find(ours.begin(), ours.end(), name) == ours.end()) unknown.push_back(name);
  if (!unknown.empty())
    throw std::runtime_error(where + ": the log has column(s) " + joined(unknown) +
                             " that this firmware_app does not know: the log comes from a newer firmware_app; replay it "
                             "with the build that wrote it");
  if (!repeated.empty()) throw std::runtime_error(where + ": column(s) " + joined(repeated) + " appear more than once");
  return source;
}

}  // namespace

CsvLog read_csv_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the run log");
  CsvLog log;
  std::string line;
  int line_no = 0;
  bool header = false;
  const std::string expected = csv_header();
  const std::vector<std::string> ours = split_columns(expected);
  // Empty while the log's columns are ours in our order; else where each of ours is.
  std::vector<std::size_t> source;
  std::size_t log_columns = 0;
  std::vector<int> row_lines;  // each row's line, for the tick sequence's messages
  int end_line = 0;
  std::uint64_t end_ticks = 0, end_dropped = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = path + ":" + std::to_string(line_no);
    // getline stops at the end of the file without a newline only in a cut line, whose
    // last field would read short (a number cut to its first digits).
    if (in.eof())
      throw std::runtime_error(where + ": the line has no line end: the log was cut inside it (truncated)");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (end_line)
      throw std::runtime_error(where + ": a line after the end record of line " + std::to_string(end_line));
    if (line.rfind(kEndRecordPrefix, 0) == 0) {
      unsigned long long t = 0, d = 0;
      int used = 0;
      const std::string rest = line.substr(std::string(kEndRecordPrefix).size());
      if (std::sscanf(rest.c_str(), "%llu ticks written, %llu tick records dropped%n", &t, &d, &used) != 2 ||
          used != static_cast<int>(rest.size()))
        throw std::runtime_error(where + ": expected the end record '" + kEndRecordPrefix +
                                 "N ticks written, D tick records dropped'");
      end_line = line_no;
      end_ticks = t;
      end_dropped = d;
      continue;
    }
    if (line.rfind("# ", 0) == 0) {
      const auto colon = line.find(": ");
      if (colon != std::string::npos) log.meta[line.substr(2, colon - 2)] = line.substr(colon + 2);
      continue;
    }
    if (!header) {
      const std::vector<std::string> got = split_columns(line);
      if (line != expected) source = column_sources(where, got, ours);
      log_columns = got.size();
      header = true;
      continue;
    }
    std::string row;
    if (!source.empty()) {  // the log's order differs: put its fields in ours
      const std::vector<std::string> fields = split_columns(line);
      if (fields.size() != log_columns)
        throw std::runtime_error(where + ": expected " + std::to_string(log_columns) + " fields (the header's), got " +
                                 std::to_string(fields.size()));
      for (std::size_t i = 0; i < source.size(); ++i) row += (i ? "," : "") + fields[source[i]];
    }
    TickRecord r;
    std::string why;
    if (!parse_csv_row(source.empty() ? line : row, r, &why)) throw std::runtime_error(where + ": " + why);
    log.rows.push_back(r);
    row_lines.push_back(line_no);
  }
  if (!header) throw std::runtime_error(path + ": no header line: not a firmware log");
  // The replay re-runs the executive from its first tick: every tick must be there.
  const std::string dropped =
      end_dropped ? " (the end record counts " + std::to_string(end_dropped) + " tick records dropped: the run's log ring was full)" : "";
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const std::uint64_t want = i == 0 ? 0 : log.rows[i - 1].tick + 1;
    const std::uint64_t got = log.rows[i].tick;
    if (got == want) continue;
    const std::string where = path + ":" + std::to_string(row_lines[i]) + ": tick " + std::to_string(got);
    if (got < want)
      throw std::runtime_error(where + (i ? " after tick " + std::to_string(want - 1) : std::string()) +
                               ": expected tick " + std::to_string(want) + " (ticks run 0, 1, 2, ...)");
    throw std::runtime_error(where + (i ? " follows tick " + std::to_string(want - 1) : std::string(" is the first row")) + ": tick " +
                             std::to_string(want) + (got - want > 1 ? " to " + std::to_string(got - 1) + " are" : " is") + " missing" +
                             dropped);
  }
  if (!end_line)
    throw std::runtime_error(path + ": no end record ('" + kEndRecordPrefix + "N ticks written, ...' after the last row): the log " +
                             "is truncated (the run did not close it: killed or crashed, or the file was cut at a line end) " +
                             "or comes from a firmware_app older than the end record");
  if (end_ticks != log.rows.size())
    throw std::runtime_error(path + ":" + std::to_string(end_line) + ": the end record counts " + std::to_string(end_ticks) +
                             " ticks written, the log has " + std::to_string(log.rows.size()) + " rows" + dropped);
  log.dropped_tick_records = end_dropped;
  return log;
}

namespace {
bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
std::string both(const char* name, double a, double b) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s: logged %.17g, replayed %.17g", name, a, b);
  return buf;
}
}  // namespace

std::string compare_outputs(const fsm::Outputs& a, const fsm::Outputs& b) {
  static const char* names[] = {"position_rad", "velocity_rad_per_s", "kp_nm_per_rad", "kd_nm_s_per_rad", "torque_ff_nm"};
  for (int j = 0; j < 2; ++j) {
    const auto& x = a.joints[j];
    const auto& y = b.joints[j];
    const double xs[] = {x.position_rad, x.velocity_rad_per_s, x.kp_nm_per_rad, x.kd_nm_s_per_rad, x.torque_ff_nm};
    const double ys[] = {y.position_rad, y.velocity_rad_per_s, y.kp_nm_per_rad, y.kd_nm_s_per_rad, y.torque_ff_nm};
    for (int i = 0; i < 5; ++i)
      if (!same(xs[i], ys[i])) return both((std::string(j ? "knee." : "hip.") + names[i]).c_str(), xs[i], ys[i]);
  }
  if (a.phase != b.phase) return "phase: logged " + std::to_string(static_cast<int>(a.phase)) + ", replayed " + std::to_string(static_cast<int>(b.phase));
  if (a.fault != b.fault) return "fault: logged " + std::to_string(static_cast<int>(a.fault)) + ", replayed " + std::to_string(static_cast<int>(b.fault));
  if (a.jumps_completed != b.jumps_completed) return "jumps_completed differs";
  if (a.contact != b.contact) return "contact differs";
  const std::pair<const char*, std::uint32_t fsm::Outputs::*> counters[] = {
      {"jump_index", &fsm::Outputs::jump_index},
      {"thrust_aborts", &fsm::Outputs::thrust_aborts},
      {"foot_hops", &fsm::Outputs::foot_hops},
      {"foot_placement_timeouts", &fsm::Outputs::foot_placement_timeouts}};
  for (const auto& [name, member] : counters)
    if (a.*member != b.*member)
      return std::string(name) + ": logged " + std::to_string(a.*member) + ", replayed " + std::to_string(b.*member);
  for (const OutputScalar& f : output_scalars())
    if (!same(a.*f.member, b.*f.member)) return both(f.name, a.*f.member, b.*f.member);
  return {};
}

ReplayResult replay_ticks(const std::vector<TickRecord>& rows, TickStepper& stepper) {
  ReplayResult r;
  for (const TickRecord& row : rows) {
    const fsm::Outputs& out = stepper.step(row.inputs);
    ++r.ticks;
    const std::string d = compare_outputs(row.outputs, out);
    if (!d.empty()) {
      r.identical = false;
      r.first_differing_tick = row.tick;
      r.difference = d;
      return r;
    }
  }
  return r;
}

CandumpSummary decode_candump_log(const std::string& path, const FirmwareConfig& c, std::ostream& out) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the frame log");
  CandumpSummary s;
  std::string line;
  int line_no = 0;
  char buf[256];
  while (std::getline(in, line)) {
    ++line_no;
    // A line cut by a truncation can still parse (fewer data bytes): refused as cut.
    if (in.eof())
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": the line has no line end: the log was cut inside it (truncated)");
    if (line.empty()) continue;
    std::string why;
    const auto p = parse_candump_line(line, &why);
    if (!p) throw std::runtime_error(path + ":" + std::to_string(line_no) + ": " + why);
    ++s.lines;
    const double t = static_cast<double>(p->timestamp_us) * 1e-6;
    if (p->is_error) {
      ++s.errors;
      std::snprintf(buf, sizeof buf, "%.6f %s ERROR classes 0x%X%s", t, p->interface.c_str(), static_cast<unsigned>(p->error_classes),
                    (p->error_classes & bus_error::kBusOff) ? " (bus-off)" : "");
      out << buf << "\n";
      continue;
    }
    const CanFrame& f = p->frame;
    int cmd = -1;
    for (int j = 0; j < 2; ++j)
      if (f.id == c.drives[j].id) cmd = j;
    if (cmd >= 0) {
      if (const auto sp = as_special(f)) {
        ++s.special;
        const char* what = *sp == SpecialCommand::kEnterMotorMode ? "ENTER-MOTOR-MODE" : *sp == SpecialCommand::kExitMotorMode ? "EXIT-MOTOR-MODE" : "SET-ZERO";
        std::snprintf(buf, sizeof buf, "%.6f %s -> %s %s", t, p->interface.c_str(), c.drives[cmd].joint.c_str(), what);
      } else if (f.dlc == 8) {
        ++s.commands;
        const DriveCommand d = decode_command(f, c.drives[cmd].ranges);
        std::snprintf(buf, sizeof buf, "%.6f %s -> %s q_ref %.4f rad v_ref %.3f rad/s kp %.2f kd %.3f tau_ff %.3f Nm", t,
                      p->interface.c_str(), c.drives[cmd].joint.c_str(), d.position_rad, d.velocity_rad_per_s, d.kp_nm_per_rad,
                      d.kd_nm_s_per_rad, d.torque_ff_nm);
      } else {
        ++s.other;
        std::snprintf(buf, sizeof buf, "%.6f %s -> %s %d-byte frame (not a command)", t, p->interface.c_str(), c.drives[cmd].joint.c_str(), f.dlc);
      }
      out << buf << "\n";
      continue;
    }
    if (f.id == c.host_id && f.dlc >= 1) {
      int j = -1;
      for (int k = 0; k < 2; ++k)
        if (c.drives[k].id == f.data[0]) j = k;
      const auto r = j >= 0 ? decode_reply(f, c.drives[j].ranges) : std::nullopt;
      if (r) {
        ++s.replies;
        int n = std::snprintf(buf, sizeof buf, "%.6f %s <- %s q %.4f rad v %.3f rad/s tau %.3f Nm", t, p->interface.c_str(),
                              c.drives[j].joint.c_str(), r->position_rad, r->velocity_rad_per_s, r->torque_nm);
        if (r->has_bus_voltage) std::snprintf(buf + n, sizeof buf - n, " bus %.2f V", r->bus_voltage_v);
        out << buf << "\n";
        continue;
      }
    }
    ++s.other;
    out << line << "  (not a frame of this leg's drives)\n";
  }
  return s;
}

}  // namespace springbok::firmware_app
