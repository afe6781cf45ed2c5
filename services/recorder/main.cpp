// amdtdc-recorder: records the loop and supervision topics of a running system into
// `--out DIR` (docs/recording.md), for `amdtdc recording-csv` and `amdtdc replay`.
#include <spdlog/spdlog.h>

#include "amdtdc/common/realtime.hpp"
#include "amdtdc/service/service.hpp"
#include "recorder_service.hpp"

int main(int argc, char** argv) {
  amdtdc::service::ServiceOptions o;
  o.name = "recorder";
  if (int rc = amdtdc::service::ParseOptions(argc, argv, o); rc >= 0) return rc;
  return amdtdc::service::RunService(o, [&] {
    // The scenario is not needed to record, but a bad one is refused as every service does.
    const amdtdc::config::Scenario scenario = amdtdc::service::LoadScenario(o);
    spdlog::info("scenario {}, domain {}", scenario.file.string(), o.domain);
    // SCHED_FIFO (RecorderPriority), inherited by the Fast DDS receive threads. At normal
    // priority it was starved by the FIFO loop processes in lockstep until its socket buffer
    // overflowed: 565 of 5000 samples recorded. Its readers are best effort, so however late it
    // runs it cannot slow a loop writer down. The disk writer thread runs at normal priority.
    const auto r = amdtdc::rt::EnableRealtime(amdtdc::recorder::RecorderPriority(o.pacing));
    if (!r.warnings.empty()) spdlog::warn("{}", r.warnings);
    amdtdc::transport::Participant participant(
        amdtdc::service::ParticipantFor(o, "amdtdc-recorder"));
    amdtdc::service::Counters counters;
    amdtdc::recorder::RecorderService recorder(o, participant, counters);
    amdtdc::service::HeartbeatPublisher heartbeat(participant, o.name, counters);
    return recorder.Run();
  });
}
