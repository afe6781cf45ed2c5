#pragma once

#include <cstdint>
#include <string>

namespace amdtdc::rt {

/// CLOCK_MONOTONIC in nanoseconds (system-wide: comparable between processes of one host).
std::int64_t MonotonicNs();

/// Sleeps until CLOCK_MONOTONIC reaches t_ns (absolute, clock_nanosleep TIMER_ABSTIME), so
/// that a periodic loop does not drift. Returns at once if t_ns has passed.
void SleepUntilNs(std::int64_t t_ns);

/// What EnableRealtime could do; `warnings` says what the OS refused, for a log line.
struct RealtimeReport {
  bool fifo = false;    ///< SCHED_FIFO at the asked priority
  bool locked = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  std::string warnings;
};

/// Asks for SCHED_FIFO at `priority` for the calling thread (threads created afterwards
/// inherit it, so call this before creating DDS entities) and locks memory. First makes the
/// default stack of new threads small (`thread_stack_bytes`) so that locking all memory does
/// not make every thread's full default stack resident. Never fails: a refused step is
/// reported in `warnings`.
RealtimeReport EnableRealtime(int priority, std::size_t thread_stack_bytes = 512 * 1024);

/// Puts the calling thread back on normal (SCHED_OTHER) scheduling: for the helper threads of a
/// real-time process (heartbeat, recorder) that must never preempt its loop.
void UseNormalScheduling();

}  // namespace amdtdc::rt
