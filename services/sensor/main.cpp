// amdtdc-sensor: samples the plant outputs and publishes the measurement the controller uses.
// Today it passes them through faithfully (noise and filtering models come later); in a real
// building it reads the DAQ instead.
#include <spdlog/spdlog.h>

#include <cmath>

#include "amdtdc/common/alloc_counter.hpp"
#include "amdtdc/common/realtime.hpp"
#include "amdtdc/service/service.hpp"

namespace {

using namespace amdtdc;

bool Finite(const transport::PlantOutputMsg& m) {
  return std::isfinite(m.disp_m) && std::isfinite(m.vel_mps) && std::isfinite(m.accel_mps2) &&
         std::isfinite(m.applied_force_n);
}

int RunSensor(const service::ServiceOptions& o, double dt_s) {
  transport::Participant participant({o.domain, "amdtdc-sensor", o.qos_file});
  auto outputs = participant.MakeReader<transport::PlantOutputMsg>(transport::kPlantOutputTopic,
                                                                   service::LoopReaderProfile(o.pacing));
  auto measurements = participant.MakeWriter<transport::MeasurementMsg>(
      transport::kMeasurementTopic, service::LoopWriterProfile(o.pacing));
  auto directives = participant.MakeReader<transport::DirectiveMsg>(
      transport::kDirectiveTopic, transport::profile::kDirectiveReader);
  service::Counters counters;
  service::HeartbeatPublisher heartbeat(participant, o.name, counters);
  auto unmatched = [&] {
    std::string missing;
    if (outputs->MatchedWriters() < 1) missing += "a writer of plant outputs (plant); ";
    if (measurements->MatchedReaders() < 1) missing += "a reader of measurements (controller); ";
    return missing;
  };
  if (!service::WaitForStart(*directives, o.name, counters, unmatched)) return 0;
  counters.state.store(transport::ServiceState::kRunning);

  service::DeadlineCounter deadline(std::llround(dt_s * 1e9));
  transport::PlantOutputMsg in;
  transport::MeasurementMsg out;
  std::uint64_t handled = 0, alloc_base = 0;
  while (!service::StopRequested()) {
    if (!outputs->Wait(std::chrono::milliseconds(100))) {
      if (service::StopDirected(*directives, o.name)) break;
      counters.deadline_missed.store(deadline.Total(rt::MonotonicNs()), std::memory_order_relaxed);
      continue;
    }
    while (outputs->Take(in)) {
      deadline.OnSample(rt::MonotonicNs());
      counters.samples_in.fetch_add(1, std::memory_order_relaxed);
      out.k = in.k;
      out.t_plant_ns = in.t_publish_ns;
      out.disp_m = in.disp_m;
      out.vel_mps = in.vel_mps;
      out.accel_mps2 = in.accel_mps2;
      out.applied_force_n = in.applied_force_n;
      out.quality = 0;
      if (!Finite(in)) {
        out.quality = 1;  // non-finite sample: passed on flagged, the controller holds
        counters.rejected.fetch_add(1, std::memory_order_relaxed);
      }
      out.t_publish_ns = rt::MonotonicNs();
      measurements->Write(out);
      counters.samples_out.fetch_add(1, std::memory_order_relaxed);
      counters.k.store(in.k, std::memory_order_relaxed);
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
  o.name = "sensor";
  if (int rc = service::ParseOptions(argc, argv, o); rc >= 0) return rc;
  return service::RunService(o, [&] {
    const config::Scenario scenario = service::LoadScenario(o);
    {  // both pacings: fast wake-ups (lockstep throughput, realtime latency)
      const auto r = rt::EnableRealtime(60);
      if (!r.warnings.empty()) spdlog::warn("{}", r.warnings);
    }
    spdlog::info("scenario {}:\n{}", scenario.file.string(), scenario.Describe());
    return RunSensor(o, scenario.sim.dt_s);
  });
}
