#include "springbok/firmware_app/run_log.hpp"

#include <chrono>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace springbok::firmware_app {

namespace {

const char* const kPhases[] = {"Passive", "Settle", "Stance", "Thrust", "Flight", "Touchdown", "Braking", "Recover", "Fault", "Park"};
const char* const kFaults[] = {"None", "NonFiniteInput", "PositionLimit", "SpeedLimit", "CurrentLimit", "BusUnderVoltage",
                               "BusOverVoltage", "DriveStale", "EstimatorUnhealthy", "TimeNotMonotonic", "TableRefused",
                               "NonFiniteCommand", "LiftoffNotDetected", "TouchdownNotDetected", "CommandOutOfRange",
                               "StanceLost", "StancePlacementRefused"};
const char* const kRequests[] = {"None", "Start", "Jump", "Stop", "Reset"};
const char* const kModes[] = {"Run", "Damp", "Exit", "Done"};
template <std::size_t N>
const char* name_of(const char* const (&names)[N], unsigned i) {
  return i < N ? names[i] : "?";
}
template <std::size_t N>
bool index_of(const char* const (&names)[N], const char* s, std::size_t len, unsigned& out) {
  for (unsigned i = 0; i < N; ++i)
    if (std::strlen(names[i]) == len && std::strncmp(names[i], s, len) == 0) {
      out = i;
      return true;
    }
  return false;
}

}  // namespace

const char* to_string(ControlMode m) { return name_of(kModes, static_cast<unsigned>(m)); }

namespace {

// The Outputs' scalar estimates, in CSV order. Every field of Outputs must be logged for
// the replay to compare bit for bit: the static_assert below fails when the contract
// grows, so that a new field is added here (one line) before the firmware builds again.
using DoubleField = OutputScalar;
constexpr DoubleField kOutputDoubles[] = {
    {"base_height_m", &fsm::Outputs::base_height_m},
    {"base_velocity_mps", &fsm::Outputs::base_velocity_mps},
    {"regen_energy_j", &fsm::Outputs::regen_energy_j},
    {"last_touchdown_time_s", &fsm::Outputs::last_touchdown_time_s},
    {"last_liftoff_time_s", &fsm::Outputs::last_liftoff_time_s},
    {"normal_force_n", &fsm::Outputs::normal_force_n},
    {"tip_height_m", &fsm::Outputs::tip_height_m},
    {"predicted_apex_time_s", &fsm::Outputs::predicted_apex_time_s},
    {"predicted_apex_com_height_m", &fsm::Outputs::predicted_apex_com_height_m},
    {"predicted_touchdown_time_s", &fsm::Outputs::predicted_touchdown_time_s},
    {"predicted_impact_velocity_mps", &fsm::Outputs::predicted_impact_velocity_mps},
    {"jump_regen_energy_j", &fsm::Outputs::jump_regen_energy_j},
    {"landing_regen_energy_j", &fsm::Outputs::landing_regen_energy_j},
};
constexpr int kNumOutputDoubles = sizeof kOutputDoubles / sizeof kOutputDoubles[0];
// joints (10 doubles) + phase, fault, jumps_completed (one word) + contact (one word) + the
// scalars + jump_index, thrust_aborts (one word) + foot_hops, foot_placement_timeouts (one
// word), logged after the scalars.
static_assert(sizeof(fsm::Outputs) == sizeof(double) * (10 + 2 + kNumOutputDoubles + 2),
              "fsm::Outputs changed: log every field in kOutputDoubles (run_log.cpp) so replay stays bit-exact");

// Appends to a fixed buffer; `ok` turns false on overflow.
struct Row {
  char* p;
  std::size_t left;
  bool ok = true;
  void put(const char* fmt, auto... args) {
    if (!ok) return;
    const int n = std::snprintf(p, left, fmt, args...);
    if (n < 0 || static_cast<std::size_t>(n) >= left) {
      ok = false;
      return;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  void num(double x) { put(",%.17g", x); }
};

const char* fault_name(fsm::FaultCode f, char (&buf)[16]) {
  const unsigned i = static_cast<unsigned>(f);
  if (i < sizeof kFaults / sizeof kFaults[0]) return kFaults[i];
  std::snprintf(buf, sizeof buf, "%u", i);  // a code newer than this table: its number
  return buf;
}

}  // namespace

std::span<const OutputScalar> output_scalars() { return kOutputDoubles; }

std::string csv_header() {
  std::string h = "tick,time_s";
  for (const char* j : {"hip", "knee"})
    for (const char* c : {"_q_rad", "_v_rad_per_s", "_current_a", "_fresh"}) h += std::string(",") + j + c;
  h += ",bus_voltage_v,request";
  for (const char* j : {"hip", "knee"})
    for (const char* c : {"_q_ref_rad", "_v_ref_rad_per_s", "_kp_nm_per_rad", "_kd_nm_s_per_rad", "_tau_ff_nm"}) h += std::string(",") + j + c;
  h += ",phase,fault,jumps_completed,contact";
  for (const DoubleField& f : kOutputDoubles) h += std::string(",") + f.name;
  h += ",jump_index,thrust_aborts,foot_hops,foot_placement_timeouts,supervisor_trips,mode,late_ns,compute_ns";
  return h;
}

std::size_t format_csv_row(const TickRecord& r, char* out, std::size_t size) {
  const fsm::Inputs& in = r.inputs;
  const fsm::Outputs& o = r.outputs;
  Row row{out, size};
  row.put("%" PRIu64, r.tick);
  row.num(in.time_s);
  for (const auto& j : in.joints) {
    row.num(j.position_rad);
    row.num(j.velocity_rad_per_s);
    row.num(j.current_a);
    row.put(",%d", j.fresh ? 1 : 0);
  }
  row.num(in.bus_voltage_v);
  row.put(",%s", name_of(kRequests, static_cast<unsigned>(in.request)));
  for (const auto& c : o.joints)
    for (double x : {c.position_rad, c.velocity_rad_per_s, c.kp_nm_per_rad, c.kd_nm_s_per_rad, c.torque_ff_nm}) row.num(x);
  char fbuf[16];
  row.put(",%s,%s,%u,%d", name_of(kPhases, static_cast<unsigned>(o.phase)), fault_name(o.fault, fbuf),
          static_cast<unsigned>(o.jumps_completed), o.contact ? 1 : 0);
  for (const DoubleField& f : kOutputDoubles) row.num(o.*f.member);
  row.put(",%u,%u,%u,%u", static_cast<unsigned>(o.jump_index), static_cast<unsigned>(o.thrust_aborts),
          static_cast<unsigned>(o.foot_hops), static_cast<unsigned>(o.foot_placement_timeouts));
  row.put(",%u,%s,%" PRId64 ",%" PRId64 "\n", static_cast<unsigned>(r.supervisor_trips), to_string(r.mode), r.late_ns, r.compute_ns);
  return row.ok ? size - row.left : 0;
}

namespace {

struct Fields {
  static constexpr int kCount = 34 + kNumOutputDoubles;
  const char* s[kCount];
  std::size_t len[kCount];
  int n = 0;
};

// %.17g writes every finite double as a literal that reads back as itself, so a
// literal that overflows (1e400) was never written: refused. "inf"/"nan" are what it
// writes for those values, accepted here; `finite` refuses them too (the inputs).
bool number(const Fields& f, int i, double& out, bool finite = false) {
  char buf[64];
  if (f.len[i] == 0 || f.len[i] >= sizeof buf) return false;
  std::memcpy(buf, f.s[i], f.len[i]);
  buf[f.len[i]] = '\0';
  char* end = nullptr;
  errno = 0;
  out = std::strtod(buf, &end);
  if (end != buf + f.len[i]) return false;
  if (errno == ERANGE && std::isinf(out)) return false;
  return !finite || std::isfinite(out);
}
bool integer(const Fields& f, int i, std::int64_t& out) {
  char buf[32];
  if (f.len[i] == 0 || f.len[i] >= sizeof buf || f.s[i][0] == ' ') return false;
  std::memcpy(buf, f.s[i], f.len[i]);
  buf[f.len[i]] = '\0';
  char* end = nullptr;
  errno = 0;
  out = std::strtoll(buf, &end, 10);
  return end == buf + f.len[i] && errno == 0;
}

}  // namespace

bool parse_csv_row(const std::string& line_in, TickRecord& r, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  std::string_view line = line_in;
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  Fields f;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (f.n == Fields::kCount) return fail("more than " + std::to_string(Fields::kCount) + " fields");
    f.s[f.n] = line.data() + start;
    f.len[f.n] = (comma == std::string_view::npos ? line.size() : comma) - start;
    ++f.n;
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (f.n != Fields::kCount) return fail("expected " + std::to_string(Fields::kCount) + " fields, got " + std::to_string(f.n));
  std::int64_t k = 0;
  auto num = [&](int i, double& x) { return number(f, i, x); };
  // The inputs are always finite: the controller builds them from the tick count, the
  // decoded replies (bounded by the drives' ranges) and the bus voltage.
  auto input = [&](int i, double& x) { return number(f, i, x, true); };
  auto flag = [&](int i, bool& b) {
    if (f.len[i] != 1 || (f.s[i][0] != '0' && f.s[i][0] != '1')) return false;
    b = f.s[i][0] == '1';
    return true;
  };
  if (!integer(f, 0, k) || k < 0) return fail("column tick: expected a non-negative integer");
  r.tick = static_cast<std::uint64_t>(k);
  fsm::Inputs& in = r.inputs;
  fsm::Outputs& o = r.outputs;
  if (!input(1, in.time_s)) return fail("column time_s: expected a finite number");
  for (int j = 0; j < 2; ++j) {
    const int c = 2 + 4 * j;
    if (!input(c, in.joints[j].position_rad) || !input(c + 1, in.joints[j].velocity_rad_per_s) ||
        !input(c + 2, in.joints[j].current_a) || !flag(c + 3, in.joints[j].fresh))
      return fail(std::string("columns ") + (j ? "knee" : "hip") + "_*: expected finite numbers and a 0/1 fresh flag");
  }
  if (!input(10, in.bus_voltage_v)) return fail("column bus_voltage_v: expected a finite number");
  unsigned e = 0;
  if (!index_of(kRequests, f.s[11], f.len[11], e)) return fail("column request: expected None, Start, Jump, Stop or Reset");
  in.request = static_cast<fsm::Request>(e);
  for (int j = 0; j < 2; ++j) {
    const int c = 12 + 5 * j;
    fsm::JointCommand& m = o.joints[j];
    if (!num(c, m.position_rad) || !num(c + 1, m.velocity_rad_per_s) || !num(c + 2, m.kp_nm_per_rad) || !num(c + 3, m.kd_nm_s_per_rad) ||
        !num(c + 4, m.torque_ff_nm))
      return fail(std::string("command columns of the ") + (j ? "knee" : "hip") + ": expected numbers");
  }
  if (!index_of(kPhases, f.s[22], f.len[22], e)) return fail("column phase: expected a phase name");
  o.phase = static_cast<fsm::Phase>(e);
  if (index_of(kFaults, f.s[23], f.len[23], e)) {
    o.fault = static_cast<fsm::FaultCode>(e);
  } else if (integer(f, 23, k) && k >= 0 && k < 256) {
    o.fault = static_cast<fsm::FaultCode>(k);
  } else {
    return fail("column fault: expected a fault name or code");
  }
  if (!integer(f, 24, k) || k < 0 || k > 0xFFFFFFFFll) return fail("column jumps_completed: expected a non-negative integer");
  o.jumps_completed = static_cast<std::uint32_t>(k);
  if (!flag(25, o.contact)) return fail("column contact: expected 0 or 1");
  for (int i = 0; i < kNumOutputDoubles; ++i)
    if (!num(26 + i, o.*kOutputDoubles[i].member)) return fail(std::string("column ") + kOutputDoubles[i].name + ": expected a number");
  const int u = 26 + kNumOutputDoubles;
  if (!integer(f, u, k) || k < 0 || k > 0xFFFFFFFFll) return fail("column jump_index: expected a non-negative integer");
  o.jump_index = static_cast<std::uint32_t>(k);
  if (!integer(f, u + 1, k) || k < 0 || k > 0xFFFFFFFFll) return fail("column thrust_aborts: expected a non-negative integer");
  o.thrust_aborts = static_cast<std::uint32_t>(k);
  if (!integer(f, u + 2, k) || k < 0 || k > 0xFFFFFFFFll) return fail("column foot_hops: expected a non-negative integer");
  o.foot_hops = static_cast<std::uint32_t>(k);
  if (!integer(f, u + 3, k) || k < 0 || k > 0xFFFFFFFFll)
    return fail("column foot_placement_timeouts: expected a non-negative integer");
  o.foot_placement_timeouts = static_cast<std::uint32_t>(k);
  const int t = u + 4;
  if (!integer(f, t, k) || k < 0 || k > 0xFFFFFFFFll) return fail("column supervisor_trips: expected a non-negative integer");
  r.supervisor_trips = static_cast<std::uint32_t>(k);
  if (!index_of(kModes, f.s[t + 1], f.len[t + 1], e)) return fail("column mode: expected Run, Damp, Exit or Done");
  r.mode = static_cast<ControlMode>(e);
  if (!integer(f, t + 2, r.late_ns) || !integer(f, t + 3, r.compute_ns)) return fail("timing columns: expected integers");
  return true;
}

RunLogPaths run_log_paths(const std::string& dir, const std::string& run_name) {
  const std::string base = (dir.empty() ? std::string(".") : dir) + "/firmware_" + run_name;
  return {base + ".csv", base + ".log"};
}

LogWriter::LogWriter(const RunLogPaths& paths, const std::string& interface_name, const std::vector<std::string>& meta,
                     std::size_t tick_capacity, std::size_t frame_capacity)
    : paths_(paths), interface_(interface_name), ticks_(tick_capacity), frames_(frame_capacity) {
  csv_ = std::fopen(paths.csv.c_str(), "w");
  if (!csv_) throw std::runtime_error("cannot create the run log " + paths.csv + ": " + std::strerror(errno));
  candump_ = std::fopen(paths.candump.c_str(), "w");
  if (!candump_) {
    std::fclose(csv_);
    throw std::runtime_error("cannot create the frame log " + paths.candump + ": " + std::strerror(errno));
  }
  for (const std::string& m : meta) std::fprintf(csv_, "# %s\n", m.c_str());
  std::fprintf(csv_, "%s\n", csv_header().c_str());
  thread_ = std::thread([this] { run(); });
}

LogWriter::~LogWriter() {
  try {
    close();
  } catch (...) {
  }
}

bool LogWriter::drain() {
  bool any = false;
  char buf[1024];
  TickRecord t;
  while (ticks_.pop(t)) {
    const std::size_t n = format_csv_row(t, buf, sizeof buf);
    if (n == 0 || std::fwrite(buf, 1, n, csv_) != n) io_error_ = true;
    else ++rows_written_;
    any = true;
  }
  FrameRecord f;
  while (frames_.pop(f)) {
    const std::string line = f.is_error ? format_candump_error_line(f.timestamp_us, interface_, f.error_classes)
                                        : format_candump_line(f.timestamp_us, interface_, f.frame);
    if (std::fprintf(candump_, "%s\n", line.c_str()) < 0) io_error_ = true;
    any = true;
  }
  return any;
}

void LogWriter::run() {
  // Polls: the loop must not make a system call to wake us. 2 ms of 1 kHz records is
  // 2 of 8192 slots.
  while (!stop_.load(std::memory_order_acquire))
    if (!drain()) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  drain();
}

void LogWriter::close() {
  if (closed_) return;
  closed_ = true;
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  // The end record: a replay refuses a log without it as truncated.
  if (!io_error_ && std::fprintf(csv_, "%s%llu ticks written, %llu tick records dropped\n", kEndRecordPrefix,
                                 static_cast<unsigned long long>(rows_written_),
                                 static_cast<unsigned long long>(ticks_.dropped())) < 0)
    io_error_ = true;
  const bool csv_bad = std::fclose(csv_) != 0;
  const bool candump_bad = std::fclose(candump_) != 0;
  if (csv_bad || candump_bad || io_error_) throw std::runtime_error("writing the run logs " + paths_.csv + " / " + paths_.candump + " failed");
}

}  // namespace springbok::firmware_app
