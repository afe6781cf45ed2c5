// Measurement probe behind the numbers in deploy/qos/amdtdc_qos.xml and
// libs/transport/README.md (not a test). One process per role, all through amdtdc::transport:
//   transport_probe pong DOMAIN             echo probe/ping back on probe/pong
//   transport_probe ping DOMAIN N PERIOD_US N round trips, one per period; prints percentiles
//   transport_probe write DOMAIN            PlantOutput at 1 kHz on probe/loop until SIGTERM
//   transport_probe read DOMAIN             take probe/loop until SIGTERM
//   transport_probe idle DOMAIN             a loop writer that writes 100 samples, then is silent
//   transport_probe blast DOMAIN            10 000 commands as fast as possible on probe/blast
//   transport_probe sink DOMAIN             a reader of probe/blast that never takes
// $WRITER_PROFILE / $READER_PROFILE override the loop profiles; $AMDTDC_QOS_FILE the file.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "amdtdc/transport/participant.hpp"

namespace {

using namespace amdtdc::transport;
using namespace std::chrono_literals;

volatile std::sig_atomic_t g_stop = 0;

std::int64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1'000'000'000LL + ts.tv_nsec;
}

const char* EnvOr(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? v : fallback;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

void Pong(Participant& p, const char* wprof, const char* rprof) {
  auto r = p.MakeReader<CommandMsg>("probe/ping", rprof);
  auto w = p.MakeWriter<CommandMsg>("probe/pong", wprof);
  CommandMsg c;
  while (!g_stop) {
    if (!r->Wait(200ms)) continue;
    while (r->Take(c)) {
      c.t_sensor_ns = NowNs();
      w->Write(c);
    }
  }
}

void Ping(Participant& p, const char* wprof, const char* rprof, int n, int period_us) {
  auto w = p.MakeWriter<CommandMsg>("probe/ping", wprof);
  auto r = p.MakeReader<CommandMsg>("probe/pong", rprof);
  while (w->MatchedReaders() < 1 || r->MatchedWriters() < 1) std::this_thread::sleep_for(10ms);
  std::this_thread::sleep_for(500ms);
  constexpr int kWarmUp = 200;
  std::vector<double> rtt_us, oneway_us;
  int lost = 0;
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < n + kWarmUp; ++i) {
    next += std::chrono::microseconds(period_us);
    std::this_thread::sleep_until(next);
    const CommandMsg c{static_cast<std::uint64_t>(i), 0, 0, NowNs(), 1.0, 0};
    w->Write(c);
    CommandMsg back;
    bool got = false;
    const std::int64_t give_up = NowNs() + 100'000'000;
    while (!got && NowNs() < give_up) {
      if (r->Take(back)) {
        got = back.k == c.k;
      } else {
        r->Wait(50ms);
      }
    }
    const std::int64_t t = NowNs();
    if (!got) {
      ++lost;
    } else if (i >= kWarmUp) {
      rtt_us.push_back(static_cast<double>(t - back.t_publish_ns) / 1e3);
      oneway_us.push_back(static_cast<double>(back.t_sensor_ns - back.t_publish_ns) / 1e3);
    }
  }
  std::printf(
      "n=%zu lost=%d round trip us: p50 %.1f p99 %.1f p99.9 %.1f max %.1f | one way us: p50 "
      "%.1f p99 %.1f p99.9 %.1f\n",
      rtt_us.size(), lost, Percentile(rtt_us, 0.5), Percentile(rtt_us, 0.99),
      Percentile(rtt_us, 0.999), Percentile(rtt_us, 1.0), Percentile(oneway_us, 0.5),
      Percentile(oneway_us, 0.99), Percentile(oneway_us, 0.999));
}

void Write(Participant& p, const char* wprof) {
  auto w = p.MakeWriter<PlantOutputMsg>("probe/loop", wprof);
  auto next = std::chrono::steady_clock::now();
  std::uint64_t k = 0;
  while (!g_stop) {
    next += 1ms;
    std::this_thread::sleep_until(next);
    w->Write(PlantOutputMsg{k++, NowNs(), 0, 0, 0, 0, 0});
  }
  std::printf("write: %llu written, DDS deadline misses %llu\n", static_cast<unsigned long long>(k),
              static_cast<unsigned long long>(w->DdsDeadlineMisses()));
}

void Read(Participant& p, const char* rprof) {
  auto r = p.MakeReader<PlantOutputMsg>("probe/loop", rprof);
  PlantOutputMsg m;
  std::uint64_t n = 0;
  while (!g_stop) {
    if (r->Wait(200ms)) {
      while (r->Take(m)) ++n;
    }
  }
  std::printf("read: %llu taken, lost %llu\n", static_cast<unsigned long long>(n),
              static_cast<unsigned long long>(r->lost()));
}

void Idle(Participant& p, const char* wprof) {
  auto w = p.MakeWriter<PlantOutputMsg>("probe/loop", wprof);
  for (std::uint64_t k = 0; k < 100; ++k) {
    w->Write(PlantOutputMsg{k, NowNs(), 0, 0, 0, 0, 0});
    std::this_thread::sleep_for(1ms);
  }
  while (!g_stop) std::this_thread::sleep_for(100ms);
  std::printf("idle: DDS deadline misses %llu\n",
              static_cast<unsigned long long>(w->DdsDeadlineMisses()));
}

void Blast(Participant& p, const char* wprof) {
  auto w = p.MakeWriter<CommandMsg>("probe/blast", wprof);
  while (w->MatchedReaders() < 1) std::this_thread::sleep_for(10ms);
  std::this_thread::sleep_for(300ms);
  int refused = 0;
  std::int64_t slowest = 0;
  const std::int64_t t0 = NowNs();
  for (std::uint64_t k = 0; k < 10000; ++k) {
    const std::int64_t a = NowNs();
    if (!w->Write(CommandMsg{k, 0, 0, a, 1.0, 0})) ++refused;
    slowest = std::max(slowest, NowNs() - a);
  }
  std::printf("blast: 10000 writes in %.1f ms, %d refused, slowest %.1f us\n",
              static_cast<double>(NowNs() - t0) / 1e6, refused, static_cast<double>(slowest) / 1e3);
}

void Sink(Participant& p, const char* rprof) {
  auto r = p.MakeReader<CommandMsg>("probe/blast", rprof);
  while (!g_stop) std::this_thread::sleep_for(100ms);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: transport_probe pong|ping|write|read|idle|blast|sink DOMAIN ...\n");
    return 2;
  }
  std::signal(SIGTERM, [](int) { g_stop = 1; });
  std::signal(SIGINT, [](int) { g_stop = 1; });
  const std::string mode = argv[1];
  const char* wprof = EnvOr("WRITER_PROFILE", profile::kLoopWriter);
  const char* rprof = EnvOr("READER_PROFILE", profile::kLoopReader);
  try {
    Participant p(ParticipantOptions{std::atoi(argv[2]), "probe-" + mode, {}});
    if (mode == "pong") {
      Pong(p, wprof, rprof);
    } else if (mode == "ping" && argc >= 5) {
      Ping(p, wprof, rprof, std::atoi(argv[3]), std::atoi(argv[4]));
    } else if (mode == "write") {
      Write(p, wprof);
    } else if (mode == "read") {
      Read(p, rprof);
    } else if (mode == "idle") {
      Idle(p, wprof);
    } else if (mode == "blast") {
      Blast(p, wprof);
    } else if (mode == "sink") {
      Sink(p, rprof);
    } else {
      std::fprintf(stderr, "transport_probe: unknown mode '%s'\n", mode.c_str());
      return 2;
    }
  } catch (const TransportError& e) {
    std::fprintf(stderr, "transport_probe: %s\n", e.what());
    return 1;
  }
  return 0;
}
