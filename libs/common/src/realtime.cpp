#include "amdtdc/common/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <cstring>

namespace amdtdc::rt {

std::int64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void SleepUntilNs(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

RealtimeReport EnableRealtime(int priority, std::size_t thread_stack_bytes) {
  RealtimeReport r;
  pthread_attr_t attr;
  if (pthread_getattr_default_np(&attr) == 0) {
    pthread_attr_setstacksize(&attr, thread_stack_bytes);
    pthread_setattr_default_np(&attr);
    pthread_attr_destroy(&attr);
  }
  sched_param sp{};
  sp.sched_priority = priority;
  if (int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); err == 0) {
    r.fifo = true;
  } else {
    r.warnings += std::string("SCHED_FIFO refused (") + std::strerror(err) +
                  "): wake-ups will be late; run as root or grant CAP_SYS_NICE. ";
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    r.locked = true;
  } else {
    r.warnings += std::string("mlockall refused (") + std::strerror(errno) +
                  "): page faults may delay the loop; raise RLIMIT_MEMLOCK. ";
  }
  return r;
}

void UseNormalScheduling() {
  sched_param sp{};
  sp.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
}

}  // namespace amdtdc::rt
