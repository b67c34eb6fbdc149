// Fuzz target: a run's CSV log, as `firmware_app replay` reads it (from a file: the
// reader takes a path), then its rows replayed against a stepper whose outputs are all
// zero, through the bit-for-bit comparison. A log is read or refused with a
// std::runtime_error; a replay of what was read ends with a result.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "springbok/firmware_app/replay.hpp"

namespace fw = springbok::firmware_app;

namespace {
class ZeroStepper final : public fw::TickStepper {
 public:
  const springbok::fsm::Outputs& step(const springbok::fsm::Inputs&) override { return outputs_; }

 private:
  springbok::fsm::Outputs outputs_{};
};
// The one file every input is written to, removed at exit.
struct ScratchFile {
  std::string path = (std::filesystem::temp_directory_path() /
                      ("springbok_log_replay_fuzz_" + std::to_string(::getpid()) + ".csv"))
                         .string();
  ~ScratchFile() { std::filesystem::remove(path); }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const ScratchFile scratch;
  const std::string& path = scratch.path;
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const fw::CsvLog log = fw::read_csv_log(path);
    ZeroStepper stepper;
    const fw::ReplayResult r = fw::replay_ticks(log.rows, stepper);
    if (!r.identical && r.difference.empty()) __builtin_trap();  // a difference is named
  } catch (const std::runtime_error&) {
  }
  return 0;
}
