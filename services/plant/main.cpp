// amdtdc-plant: the building and its actuator (or, in a real building, the DAQ and driver).
#include <spdlog/spdlog.h>

#include "amdtdc/common/realtime.hpp"
#include "amdtdc/service/service.hpp"
#include "amdtdc/sim/setup.hpp"
#include "plant_service.hpp"

int main(int argc, char** argv) {
  amdtdc::service::ServiceOptions o;
  o.name = "plant";
  if (int rc = amdtdc::service::ParseOptions(argc, argv, o); rc >= 0) return rc;
  return amdtdc::service::RunService(o, [&] {
    const amdtdc::config::Scenario scenario = amdtdc::service::LoadScenario(o);
    const amdtdc::sim::SimSetup setup = amdtdc::sim::BuildSetup(scenario, true);
    // Both pacings: fast wake-ups (lockstep throughput, realtime latency).
    const auto rt = amdtdc::rt::EnableRealtime(60);
    if (!rt.warnings.empty()) spdlog::warn("{}", rt.warnings);
    spdlog::info("scenario {}:\n{}", scenario.file.string(), scenario.Describe());
    amdtdc::transport::Participant participant(amdtdc::service::ParticipantFor(o, "amdtdc-plant"));
    amdtdc::service::Counters counters;
    amdtdc::plant::PlantService plant(o, setup, scenario.safety, participant, counters);
    amdtdc::service::HeartbeatPublisher heartbeat(participant, o.name, counters);
    return plant.Run();
  });
}
