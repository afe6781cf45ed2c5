// amdtdc-wind: publishes the scenario's wind load (libs/wind) in blocks of 100 steps.
//   realtime: paced by the wall clock, one second ahead of the plant's need;
//   lockstep: as fast as the plant takes them (reliable KEEP_ALL with bounded history: the
//             writer waits while the plant's queue is full).
#include <spdlog/spdlog.h>

#include <cmath>

#include "amdtdc/common/error.hpp"
#include "amdtdc/common/realtime.hpp"
#include "amdtdc/service/service.hpp"
#include "amdtdc/sim/setup.hpp"

namespace {

using namespace amdtdc;
constexpr std::uint32_t kBlockSteps = 100;
constexpr std::int64_t kLeadSteps = 1000;

int RunWind(const service::ServiceOptions& o, const sim::SimSetup& setup, std::uint64_t steps) {
  transport::Participant participant(service::ParticipantFor(o, "amdtdc-wind"));
  auto writer = participant.MakeWriter<transport::WindBlockMsg>(transport::kWindTopic,
                                                                transport::profile::kWindWriter);
  auto directives = participant.MakeReader<transport::DirectiveMsg>(
      transport::kDirectiveTopic, transport::profile::kDirectiveReader);
  service::Counters counters;
  service::HeartbeatPublisher heartbeat(participant, o.name, counters);
  auto unmatched = [&] {
    return writer->MatchedReaders() < 1 ? std::string("a reader of wind (plant); ") : "";
  };
  if (!service::WaitForStart(*directives, o.name, counters, unmatched)) return 0;
  counters.state.store(transport::ServiceState::kRunning);
  // Installed (--forever): the wind is the plant's, from its step 0. A plant that restarts
  // starts again at step 0, so the wind leaves with a failure and systemd starts it afresh.
  std::unique_ptr<transport::Reader<transport::HeartbeatMsg>> heartbeats;
  if (o.forever) {
    heartbeats = participant.MakeReader<transport::HeartbeatMsg>(
        transport::kHeartbeatTopic, transport::profile::kStatusReader);
  }
  std::uint32_t plant_pid = 0;
  transport::HeartbeatMsg hb;
  auto plant_restarted = [&] {
    while (heartbeats && heartbeats->Take(hb)) {
      if (hb.service != "plant" || hb.state == transport::ServiceState::kStarting) continue;
      if (plant_pid == 0 && hb.state == transport::ServiceState::kRunning) plant_pid = hb.pid;
      if (plant_pid != 0 && hb.pid != plant_pid) return true;
    }
    return false;
  };

  const int columns = setup.wind.columns();
  const std::int64_t period_ns = std::llround(setup.dt_s * 1e9);
  const std::int64_t t0 = rt::MonotonicNs();
  transport::WindBlockMsg block;
  block.columns = static_cast<std::uint16_t>(columns);
  block.dt_s = setup.dt_s;
  std::vector<double> ramped(static_cast<std::size_t>(columns));
  // One block past the run, so the plant never waits for its last row.
  const std::uint64_t total =
      setup.wind.periodic() ? steps + kBlockSteps
                            : std::min<std::uint64_t>(steps + kBlockSteps,
                                                      static_cast<std::uint64_t>(setup.wind.rows()));
  for (std::uint64_t first = 0; first < total && !service::StopRequested(); first += kBlockSteps) {
    if (o.pacing == service::Pacing::kRealtime) {
      rt::SleepUntilNs(t0 + (static_cast<std::int64_t>(first) - kLeadSteps) * period_ns);
    }
    block.first_k = first;
    block.count = static_cast<std::uint32_t>(std::min<std::uint64_t>(kBlockSteps, total - first));
    block.last = first + block.count >= total;
    block.forces_n.resize(static_cast<std::size_t>(block.count) * columns);
    for (std::uint32_t i = 0; i < block.count; ++i) {
      const double* row = setup.wind.RampedRow(static_cast<std::int64_t>(first + i), ramped.data());
      std::copy_n(row, columns, block.forces_n.begin() + static_cast<std::ptrdiff_t>(i) * columns);
    }
    while (!writer->Write(block)) {  // KEEP_ALL: waits while the plant's queue is full
      if (service::StopRequested()) return 0;
      counters.Alive(rt::MonotonicNs());
    }
    counters.Alive(rt::MonotonicNs());
    counters.samples_out.fetch_add(1, std::memory_order_relaxed);
    counters.k.store(first + block.count - 1, std::memory_order_relaxed);
    if (plant_restarted()) {
      spdlog::warn("the plant restarted (pid {} after {}): leaving, to be started afresh for its "
                   "step 0", hb.pid, plant_pid);
      counters.state.store(transport::ServiceState::kFailed);
      counters.SetDetail("the plant restarted");
      return 3;
    }
  }
  counters.state.store(transport::ServiceState::kFinished);
  while (!service::StopRequested() && !service::StopDirected(*directives, o.name)) {
    counters.Alive(rt::MonotonicNs());
    directives->Wait(std::chrono::milliseconds(100));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  service::ServiceOptions o;
  o.name = "wind";
  if (int rc = service::ParseOptions(argc, argv, o); rc >= 0) return rc;
  return service::RunService(o, [&] {
    const config::Scenario scenario = service::LoadScenario(o);
    const sim::SimSetup setup = sim::BuildSetup(scenario, true);
    spdlog::info("scenario {}:\n{}", scenario.file.string(), scenario.Describe());
    const std::uint64_t steps = service::StepsToRun(o, setup.dt_s, setup.steps);
    if (o.forever && !setup.wind.periodic()) {
      throw InputError("--forever: the wind load of wind.csv ends after " +
                       std::to_string(setup.wind.rows() * setup.dt_s) +
                       " s; an installed site needs generated wind (wind.source kaimal or across, "
                       "which repeats seamlessly)");
    }
    if (!o.forever && !setup.wind.Covers(static_cast<std::int64_t>(steps))) {
      throw InputError("--duration " + std::to_string(o.duration_s) +
                       " s is longer than the wind load in wind.csv");
    }
    return RunWind(o, setup, steps);
  });
}
