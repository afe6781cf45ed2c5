// amdtdc-deadline-probe: a plant-output writer at 1 kHz for tests of deadline accounting.
//   amdtdc-deadline-probe DOMAIN SECONDS PAUSE_AT_S PAUSE_MS
// publishes sample k every period on the loop QoS, goes silent for PAUSE_MS at PAUSE_AT_S,
// then carries on until SECONDS.
#include <cstdlib>

#include "amdtdc/common/realtime.hpp"
#include "amdtdc/transport/participant.hpp"

int main(int argc, char** argv) {
  if (argc != 5) return 2;
  using namespace amdtdc;
  const int domain = std::atoi(argv[1]);
  const double seconds = std::atof(argv[2]), pause_at = std::atof(argv[3]);
  const double pause_ms = std::atof(argv[4]);
  rt::EnableRealtime(60);
  transport::Participant p({domain, "amdtdc-deadline-probe", {}});
  auto w = p.MakeWriter<transport::PlantOutputMsg>(transport::kPlantOutputTopic,
                                                   transport::profile::kLoopWriter);
  for (int i = 0; i < 500 && w->MatchedReaders() < 1; ++i) rt::SleepUntilNs(rt::MonotonicNs() + 10'000'000);
  const std::int64_t period = 1'000'000;
  std::int64_t t = rt::MonotonicNs();
  transport::PlantOutputMsg m;
  bool paused = false;
  for (std::uint64_t k = 0; static_cast<double>(k) * 1e-3 < seconds; ++k) {
    if (!paused && static_cast<double>(k) * 1e-3 >= pause_at) {
      paused = true;
      t += static_cast<std::int64_t>(pause_ms * 1e6);
    }
    rt::SleepUntilNs(t);
    m.k = k;
    m.t_publish_ns = rt::MonotonicNs();
    w->Write(m);
    t += period;
  }
  rt::SleepUntilNs(rt::MonotonicNs() + 200'000'000);
  return 0;
}
