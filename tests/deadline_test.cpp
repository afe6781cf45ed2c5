// Deadline accounting of the loop streams (label `timing`): one miss per missed period from
// sample arrival times, and no CPU burnt while a writer is silent.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include "amdtdc/common/realtime.hpp"
#include "amdtdc/service/service.hpp"
#include "amdtdc/transport/participant.hpp"
#include "test_util.hpp"

namespace amdtdc::testing {
namespace {

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

pid_t StartProbe(int domain, double seconds, double pause_at, double pause_ms) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string exe = (kBin / "amdtdc-deadline-probe").string();
    execl(exe.c_str(), exe.c_str(), std::to_string(domain).c_str(),
          std::to_string(seconds).c_str(), std::to_string(pause_at).c_str(),
          std::to_string(pause_ms).c_str(), nullptr);
    _exit(127);
  }
  return pid;
}

TEST(DeadlineAccounting, WriterPausedFor100msCounts100Misses) {
  const int domain = UniqueDomain(31);
  transport::Participant p({domain, "deadline-test", {}});
  auto r = p.MakeReader<transport::PlantOutputMsg>(transport::kPlantOutputTopic,
                                                   transport::profile::kLoopReader);
  const pid_t probe = StartProbe(domain, 2.0, 1.0, 100.0);
  service::DeadlineCounter counter(1'000'000);
  transport::PlantOutputMsg m;
  std::uint64_t samples = 0;
  const std::int64_t until = rt::MonotonicNs() + 15'000'000'000;
  while (rt::MonotonicNs() < until && (samples == 0 || m.k + 1 < 1900)) {
    if (!r->Wait(std::chrono::milliseconds(100))) continue;
    while (r->Take(m)) {
      counter.OnSample(rt::MonotonicNs());
      ++samples;
    }
  }
  int status = 0;
  waitpid(probe, &status, 0);
  EXPECT_GT(samples, 1800u);
  // The pause is the longest silence: 100 missed periods, give or take the reader's own
  // wake-up jitter. Stalls of a shared host add gaps elsewhere in the stream, which count too
  // (the reader cannot tell them apart) but are not this test's business.
  EXPECT_NEAR(static_cast<double>(counter.worst()), 100.0, 5.0);
  EXPECT_GE(counter.closed(), counter.worst());
}

TEST(DeadlineAccounting, SilentWriterDoesNotMakeTheReaderBurnCpu) {
  const int domain = UniqueDomain(32);
  transport::Participant p({domain, "deadline-test", {}});
  auto r = p.MakeReader<transport::PlantOutputMsg>(transport::kPlantOutputTopic,
                                                   transport::profile::kLoopReader);
  // 0.5 s of samples, then silence for 2 s (the writer is alive but publishes nothing).
  const pid_t probe = StartProbe(domain, 0.6, 0.5, 2000.0);
  transport::PlantOutputMsg m;
  std::uint64_t samples = 0;
  while (samples < 400) {
    if (r->Wait(std::chrono::milliseconds(100))) {
      while (r->Take(m)) ++samples;
    }
  }
  while (m.k < 499) {
    if (r->Wait(std::chrono::milliseconds(100))) {
      while (r->Take(m)) ++samples;
    }
  }
  const double cpu0 = CpuSeconds();
  const std::int64_t t0 = rt::MonotonicNs();
  while (rt::MonotonicNs() - t0 < 1'000'000'000) r->Wait(std::chrono::milliseconds(100));
  const double cpu = CpuSeconds() - cpu0;
  int status = 0;
  waitpid(probe, &status, 0);
  // A deadline-callback storm would take most of a core; idle waiting takes well under 5 %.
  EXPECT_LT(cpu, 0.05) << "CPU seconds used in one silent second";
}

}  // namespace
}  // namespace amdtdc::testing
