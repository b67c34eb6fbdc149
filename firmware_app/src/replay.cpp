#include "springbok/firmware_app/replay.hpp"

#include <bit>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "springbok/firmware_app/mit_codec.hpp"
#include "springbok/firmware_app/supervisor.hpp"

namespace springbok::firmware_app {

CsvLog read_csv_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the run log");
  CsvLog log;
  std::string line;
  int line_no = 0;
  bool header = false;
  const std::string expected = csv_header();
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.rfind("# ", 0) == 0) {
      const auto colon = line.find(": ");
      if (colon != std::string::npos) log.meta[line.substr(2, colon - 2)] = line.substr(colon + 2);
      continue;
    }
    if (!header) {
      if (line != expected)
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": expected the firmware log's header line (" +
                                 expected.substr(0, 40) + "...): a log of another version or not a firmware log");
      header = true;
      continue;
    }
    TickRecord r;
    std::string why;
    if (!parse_csv_row(line, r, &why)) throw std::runtime_error(path + ":" + std::to_string(line_no) + ": " + why);
    log.rows.push_back(r);
  }
  if (!header) throw std::runtime_error(path + ": no header line: not a firmware log");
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
