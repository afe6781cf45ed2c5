// amdtdc-controller: the TDC law (libs/control) on the measurement stream, one command per
// sample.
#include <spdlog/spdlog.h>

#include <cmath>

#include "amdtdc/common/realtime.hpp"
#include "amdtdc/control/tdc.hpp"
#include "amdtdc/service/relay.hpp"
#include "amdtdc/sim/setup.hpp"

namespace {

using namespace amdtdc;

bool Usable(const transport::MeasurementMsg& m) {
  return m.quality == 0 && std::isfinite(m.disp_m) && std::isfinite(m.vel_mps) &&
         std::isfinite(m.accel_mps2) && std::isfinite(m.applied_force_n);
}

}  // namespace

int main(int argc, char** argv) {
  service::ServiceOptions o;
  o.name = "controller";
  if (int rc = service::ParseOptions(argc, argv, o); rc >= 0) return rc;
  return service::RunService(o, [&] {
    const config::Scenario scenario = service::LoadScenario(o);
    // The building is built here only to resolve b̂ (bhat_over_b) and to refuse b̂ ≤ b/2
    // exactly as the offline CLI does.
    const sim::SimSetup setup = sim::BuildSetup(scenario, o.allow_unstable);
    const auto r = rt::EnableRealtime(60);  // both pacings: fast wake-ups
    if (!r.warnings.empty()) spdlog::warn("{}", r.warnings);
    spdlog::info("scenario {}:\n{}", scenario.file.string(), scenario.Describe());
    spdlog::info("b̂ = {} 1/kg (b̂/b = {})", setup.tdc.bhat_per_kg,
                 setup.tdc.bhat_per_kg / setup.b_true_per_kg);
    const control::TdcController controller(setup.tdc);
    control::TdcState state;
    // Measurement k → command k. An unusable measurement is answered by holding the last
    // command (the plant waits for one per sample in lockstep) and counted.
    auto command = [&](const transport::MeasurementMsg& m, transport::CommandMsg& cmd) {
      cmd.k = m.k;
      cmd.t_plant_ns = m.t_plant_ns;
      cmd.t_sensor_ns = m.t_publish_ns;
      cmd.mode = 0;
      if (!Usable(m)) {
        cmd.force_n = state.last_command_n;
        return false;
      }
      cmd.force_n = controller.Update(
          state, control::Measurement{static_cast<std::int64_t>(m.k), m.disp_m, m.vel_mps,
                                      m.accel_mps2, m.applied_force_n});
      return true;
    };
    const service::RelaySpec spec{"amdtdc-controller",
                                  transport::kMeasurementTopic,
                                  transport::kCommandTopic,
                                  "a writer of measurements (sensor)",
                                  "a reader of commands (plant)",
                                  scenario.sim.dt_s};
    return service::RunRelay<transport::MeasurementMsg, transport::CommandMsg>(o, spec, command);
  });
}
