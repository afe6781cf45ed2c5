// amdtdc-bench-tall: plant + controller step time and plant memory against the building's
// size, for the dense full model, the modal full model and the reduced model (10 modes and a
// residual). Prints a Markdown table; deploy/bench.sh tall adds the machine and the realtime
// runs and appends them to bench/RESULTS.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "amdtdc/config/scenario.hpp"
#include "amdtdc/sim/plant.hpp"
#include "amdtdc/sim/setup.hpp"

namespace {

namespace sim = amdtdc::sim;
namespace model = amdtdc::model;
using Clock = std::chrono::steady_clock;

// A graded shear tower: 20 t floors, story stiffness falling linearly from 40 to 20 MN/m.
model::Building Graded(int n) {
  std::vector<double> m(static_cast<std::size_t>(n), 2.0e4), k(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) k[static_cast<std::size_t>(i)] = 4.0e7 - 2.0e7 * i / std::max(n - 1, 1);
  model::DampingSpec d;
  d.modal_ratios.assign(static_cast<std::size_t>(n), 0.02);
  return model::Building::Shear(m, k, d);
}

struct Measured {
  double step_ns = 0.0;
  double plant_mb = 0.0;     ///< the plant's model, resident
  double realtime_mb = 0.0;  ///< plus the realtime partial steps (11 powers of two)
  double build_ms = 0.0;     ///< discretising, plant and partial steps
};

// Best of three runs of `steps` plant + controller steps.
double StepNs(const sim::Plant& plant, const amdtdc::control::TdcParams& tdc, double wind) {
  const amdtdc::control::TdcController controller(tdc);
  std::int64_t steps = 2000;
  double best = 1e300;
  // Grow the run until it lasts 0.2 s, then keep the best of three.
  for (int round = 0; round < 20; ++round) {
    sim::PlantState s = plant.InitialState();
    amdtdc::control::TdcState cs;
    const auto t0 = Clock::now();
    for (std::int64_t k = 0; k < steps; ++k) {
      const double f = controller.Update(cs, sim::Sample(plant.Output(s)));
      plant.Step(s, f, &wind);
    }
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    if (!std::isfinite(plant.Output(s).accel_mps2)) std::printf("(diverged)\n");
    if (t < 0.2) {
      steps *= 2;
      continue;
    }
    best = std::min(best, t / static_cast<double>(steps) * 1e9);
    if (round >= 2 && best < 1e300) break;
  }
  return best;
}

Measured Measure(const model::Building& b, int modes, double bhat) {
  Measured m;
  const auto t0 = Clock::now();
  const sim::ActuatorParams actuator;
  const sim::WindInput wind{1, {}};
  const sim::Plant plant = modes > 0 ? sim::Plant(model::ReduceModes(b, modes), 1e-3, actuator, wind)
                                     : sim::Plant(model::DiscretizeZoh(b, 1e-3), actuator, wind);
  const sim::Plant::PartialSteps parts = plant.MakePartialSteps(b, 10);
  m.build_ms = std::chrono::duration<double>(Clock::now() - t0).count() * 1e3;
  m.plant_mb = static_cast<double>(plant.bytes()) / 1e6;
  m.realtime_mb = static_cast<double>(plant.bytes() + parts.bytes()) / 1e6;
  m.step_ns = StepNs(plant, amdtdc::control::TdcParams{bhat, 0.1, 1.0, amdtdc::control::TdeMode::kAligned}, 1000.0);
  return m;
}

void Row(const std::string& building, const char* form, const Measured& m, const char* met) {
  std::printf("| %s | %s | %.0f ns | %.3f MB | %.3f MB | %.1f ms | %s |\n", building.c_str(), form,
              m.step_ns, m.plant_mb, m.realtime_mb, m.build_ms, met);
}

}  // namespace

int main() {
  std::printf("| building | plant form | plant + controller step | plant memory | with realtime "
              "partial steps | build | ≤ 150 ns (r = 10) |\n|---|---|---|---|---|---|---|\n");
  for (int n : {5, 20, 40, 76, 150}) {
    const model::Building b = Graded(n);
    const double bhat = 5.0 * b.modes().b_r;
    const std::string name = "graded shear, n = " + std::to_string(n);
    Row(name, "dense, all modes", Measure(b, 0, bhat), "");
    Row(name, "modal, all modes", Measure(b, n, bhat), "");
    if (n > 10) {
      const Measured r = Measure(b, 10, bhat);
      Row(name, "modal, 10 modes + residual", r, r.step_ns <= 150.0 ? "yes" : "NO");
    }
  }
  const auto preset = std::filesystem::path(AMDTDC_SOURCE_DIR) / "deploy/scenarios/tower-76.yaml";
  const sim::SimSetup tower = sim::BuildSetup(amdtdc::config::LoadScenario(preset, {}), false);
  const double bhat = tower.tdc.bhat_per_kg;
  Row("tower-76 preset", "dense, all modes", Measure(tower.building, 0, bhat), "");
  const Measured r = Measure(tower.building, 10, bhat);
  Row("tower-76 preset", "modal, 10 modes + residual", r, r.step_ns <= 150.0 ? "yes" : "NO");
  std::printf("\nOne step: plant.Step + TdcController::Update, one wind column, best of three "
              "runs of >= 0.2 s. Memory: the matrices the plant holds, and with its 11 realtime partial "
              "steps (Plant::bytes, PartialSteps::bytes); build: discretising both.\n");
  return 0;
}
