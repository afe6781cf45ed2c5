#include <cstdio>

#include "amdtdc/sim/setup.hpp"
#include "amdtdc/wind/load.hpp"
#include "commands.hpp"

namespace amdtdc::cli {

int ExportWind(const WindOptions& o) {
  const config::Scenario scenario = LoadScenario(o.scenario);
  const sim::SimSetup setup = sim::BuildSetup(scenario, true);
  const std::filesystem::path out = o.out;
  if (out.has_parent_path()) PrepareOutDir(out.parent_path());
  wind::WriteWindCsv(out, setup.wind, setup.steps, setup.building.dofs());
  std::printf("wrote %lld steps (%g s) of wind load on %d floors to %s\n",
              static_cast<long long>(setup.steps), setup.steps * setup.dt_s,
              setup.building.dofs(), out.string().c_str());
  return 0;
}

}  // namespace amdtdc::cli
