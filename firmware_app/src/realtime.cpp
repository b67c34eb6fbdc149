#include "springbok/firmware_app/realtime.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

namespace springbok::firmware_app {

std::int64_t monotonic_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

std::int64_t realtime_us() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

RealtimeSetup prepare_realtime(const LoopConfig& loop) {
  RealtimeSetup s;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0)
    s.memory_locked = true;
  else
    s.warnings.push_back(std::string("mlockall refused (") + std::strerror(errno) +
                         "): page faults may delay ticks; raise RLIMIT_MEMLOCK or run with CAP_IPC_LOCK");
  sched_param p{};
  p.sched_priority = loop.priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  if (rc == 0)
    s.fifo = true;
  else
    s.warnings.push_back(std::string("SCHED_FIFO priority ") + std::to_string(loop.priority) + " refused (" + std::strerror(rc) +
                         "): the loop runs under the normal scheduler, expect jitter; grant RLIMIT_RTPRIO or CAP_SYS_NICE");
  if (loop.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(loop.cpu, &set);
    const int a = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    if (a == 0)
      s.pinned = true;
    else
      s.warnings.push_back("CPU affinity to CPU " + std::to_string(loop.cpu) + " refused (" + std::strerror(a) + "): the loop may migrate");
  }
  return s;
}

void run_realtime(Controller& controller, double rate_hz, const volatile std::sig_atomic_t& stop, std::int64_t origin_ns) {
  const std::int64_t period_ns = static_cast<std::int64_t>(1e9 / rate_hz + 0.5);
  std::int64_t deadline = monotonic_ns();
  std::int64_t compute_ns = 0;
  while (!controller.done()) {
    deadline += period_ns;
    timespec ts{static_cast<time_t>(deadline / 1000000000), static_cast<long>(deadline % 1000000000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    const std::int64_t start = monotonic_ns();
    if (stop) controller.request_stop();
    controller.tick(TickTime{start - origin_ns, start - deadline, compute_ns});
    compute_ns = monotonic_ns() - start;
    // After an overrun of more than a period, skip the missed deadlines instead of
    // bursting to catch up (the drives want one command a millisecond, not three at once).
    const std::int64_t now = monotonic_ns();
    if (now - deadline > period_ns) deadline += ((now - deadline) / period_ns) * period_ns;
  }
}

void run_lockstep(Controller& controller, const volatile std::sig_atomic_t& stop, std::int64_t origin_ns) {
  std::int64_t compute_ns = 0;
  while (!controller.done()) {
    const std::int64_t start = monotonic_ns();
    if (stop) controller.request_stop();
    controller.tick(TickTime{start - origin_ns, 0, compute_ns});
    compute_ns = monotonic_ns() - start;
  }
}

}  // namespace springbok::firmware_app
