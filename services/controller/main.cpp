// amdtdc-controller: the TDC law (libs/control) on the measurement stream, one command per
// sample.
#include <spdlog/spdlog.h>

#include <cmath>

#include "amdtdc/common/alloc_counter.hpp"
#include "amdtdc/common/realtime.hpp"
#include "amdtdc/control/tdc.hpp"
#include "amdtdc/service/service.hpp"
#include "amdtdc/sim/setup.hpp"

namespace {

using namespace amdtdc;

bool Usable(const transport::MeasurementMsg& m) {
  return m.quality == 0 && std::isfinite(m.disp_m) && std::isfinite(m.vel_mps) &&
         std::isfinite(m.accel_mps2) && std::isfinite(m.applied_force_n);
}

int RunController(const service::ServiceOptions& o, const control::TdcParams& params,
                  double dt_s) {
  const control::TdcController controller(params);
  transport::Participant participant({o.domain, "amdtdc-controller", o.qos_file});
  auto measurements = participant.MakeReader<transport::MeasurementMsg>(
      transport::kMeasurementTopic, service::LoopReaderProfile(o.pacing));
  auto commands = participant.MakeWriter<transport::CommandMsg>(transport::kCommandTopic,
                                                                service::LoopWriterProfile(o.pacing));
  auto directives = participant.MakeReader<transport::DirectiveMsg>(
      transport::kDirectiveTopic, transport::profile::kDirectiveReader);
  service::Counters counters;
  service::HeartbeatPublisher heartbeat(participant, o.name, counters);
  auto unmatched = [&] {
    std::string missing;
    if (measurements->MatchedWriters() < 1) missing += "a writer of measurements (sensor); ";
    if (commands->MatchedReaders() < 1) missing += "a reader of commands (plant); ";
    return missing;
  };
  if (!service::WaitForStart(*directives, o.name, counters, unmatched)) return 0;
  counters.state.store(transport::ServiceState::kRunning);

  service::DeadlineCounter deadline(std::llround(dt_s * 1e9));
  control::TdcState state;
  transport::MeasurementMsg m;
  transport::CommandMsg cmd;
  std::uint64_t handled = 0, alloc_base = 0;
  while (!service::StopRequested()) {
    if (!measurements->Wait(std::chrono::milliseconds(100))) {
      if (service::StopDirected(*directives, o.name)) break;
      counters.deadline_missed.store(deadline.Total(rt::MonotonicNs()), std::memory_order_relaxed);
      continue;
    }
    while (measurements->Take(m)) {
      deadline.OnSample(rt::MonotonicNs());
      counters.samples_in.fetch_add(1, std::memory_order_relaxed);
      // An unusable measurement is answered by holding the last command (the plant waits for
      // one per sample in lockstep) and counted.
      double force = state.last_command_n;
      if (Usable(m)) {
        force = controller.Update(
            state, control::Measurement{static_cast<std::int64_t>(m.k), m.disp_m, m.vel_mps,
                                        m.accel_mps2, m.applied_force_n});
      } else {
        counters.rejected.fetch_add(1, std::memory_order_relaxed);
      }
      cmd.k = m.k;
      cmd.t_plant_ns = m.t_plant_ns;
      cmd.t_sensor_ns = m.t_publish_ns;
      cmd.force_n = force;
      cmd.mode = 0;
      cmd.t_publish_ns = rt::MonotonicNs();
      commands->Write(cmd);
      counters.samples_out.fetch_add(1, std::memory_order_relaxed);
      counters.k.store(m.k, std::memory_order_relaxed);
      counters.force_n.store(force, std::memory_order_relaxed);
      if (++handled == 1000) alloc_base = ThreadHeapAllocations();
      if (handled > 1000 && handled % 1000 == 0) {
        counters.loop_allocations.store(ThreadHeapAllocations() - alloc_base,
                                        std::memory_order_relaxed);
        counters.deadline_missed.store(deadline.closed(), std::memory_order_relaxed);
      }
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  service::ServiceOptions o;
  o.name = "controller";
  if (int rc = service::ParseOptions(argc, argv, o); rc >= 0) return rc;
  return service::RunService(o, [&] {
    const config::Scenario scenario = service::LoadScenario(o);
    // The controller needs only b̂ and the reference model; the building is built here to
    // resolve b̂ (bhat_over_b) and to refuse b̂ ≤ b/2 exactly as the offline CLI does.
    const sim::SimSetup setup = sim::BuildSetup(scenario, o.allow_unstable);
    {  // both pacings: fast wake-ups (lockstep throughput, realtime latency)
      const auto r = rt::EnableRealtime(60);
      if (!r.warnings.empty()) spdlog::warn("{}", r.warnings);
    }
    spdlog::info("scenario {}:\n{}", scenario.file.string(), scenario.Describe());
    spdlog::info("b̂ = {} 1/kg (b̂/b = {})", setup.tdc.bhat_per_kg,
                 setup.tdc.bhat_per_kg / setup.b_true_per_kg);
    return RunController(o, setup.tdc, scenario.sim.dt_s);
  });
}
