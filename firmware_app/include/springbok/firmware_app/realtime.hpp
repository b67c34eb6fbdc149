#pragma once
// The real-time side: memory locked, SCHED_FIFO and CPU affinity when permitted (a
// clear warning and on otherwise: the development machines refuse SCHED_FIFO), and
// the 1 kHz loop on clock_nanosleep with absolute deadlines on CLOCK_MONOTONIC.
#include <atomic>
#include <csignal>
#include <cstdint>
#include <string>
#include <vector>

#include "springbok/firmware_app/controller.hpp"
#include "springbok/firmware_app/firmware_config.hpp"

namespace springbok::firmware_app {

struct RealtimeSetup {
  bool memory_locked = false, fifo = false, pinned = false;
  std::vector<std::string> warnings;  ///< one line each, for stderr
};

/// mlockall, SCHED_FIFO at the configured priority, affinity to the configured CPU;
/// for the calling thread. Never throws: what is refused becomes a warning.
RealtimeSetup prepare_realtime(const LoopConfig& loop);

/// Monotonic nanoseconds.
std::int64_t monotonic_ns();
/// Wall-clock microseconds (for the candump log's timestamps).
std::int64_t realtime_us();

/// Runs `controller` at config.loop.rate_hz until it is done. `stop` is polled every
/// tick (set it from a signal handler); `origin_ns` is the monotonic time the run's
/// clock counts from.
void run_realtime(Controller& controller, double rate_hz, const volatile std::sig_atomic_t& stop, std::int64_t origin_ns);

/// Lock-step pacing for a simulated bus: ticks back to back, each paced by the drives'
/// replies (Controller::set_lockstep_reply_wait), no deadlines (lateness 0).
void run_lockstep(Controller& controller, const volatile std::sig_atomic_t& stop, std::int64_t origin_ns);

}  // namespace springbok::firmware_app
