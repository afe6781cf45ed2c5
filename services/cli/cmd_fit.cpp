#include <cstdio>

#include "amdtdc/common/error.hpp"
#include "amdtdc/model/fit.hpp"
#include "commands.hpp"

namespace amdtdc::cli {

int FitBuilding(const FitOptions& o) {
  std::vector<double> masses;
  if (!o.masses_kg.empty()) {
    masses = ParseNumberList("--masses-kg", o.masses_kg);
  } else if (!o.config.empty()) {
    const config::Scenario s = LoadScenario(ScenarioOptions{o.config, {}, true});
    if (!s.building.is_shear()) {
      throw InputError(o.config + ": fit-building needs a shear building (building.floor_mass_kg)");
    }
    masses = s.building.floor_mass_kg;
  } else {
    throw InputError("fit-building: give --masses-kg M1,M2,... or --config FILE for the masses");
  }
  const std::vector<double> freqs = ParseNumberList("--freqs-hz", o.freqs_hz);
  const model::FitResult fit = model::FitShearStiffness(masses, freqs);
  if (fit.solutions.empty()) {
    std::printf("no stiffness set found that reproduces the frequencies\n");
    return 1;
  }
  std::printf("%zu exact solution(s); rule: %s\n", fit.solutions.size(), model::FitResult::kRule);
  for (std::size_t i = 0; i < fit.solutions.size(); ++i) {
    const model::StiffnessSolution& s = fit.solutions[i];
    std::printf("%s solution %zu: story_stiffness_n_per_m: [", static_cast<int>(i) == fit.chosen ? "*" : " ", i + 1);
    for (std::size_t j = 0; j < s.story_stiffness_n_per_m.size(); ++j) {
      std::printf("%s%.12g", j ? ", " : "", s.story_stiffness_n_per_m[j]);
    }
    std::printf("]  residual %.3g\n", s.max_relative_error);
  }
  if (fit.chosen >= 0) {
    const model::StiffnessSolution& c = fit.solutions[static_cast<std::size_t>(fit.chosen)];
    std::printf("chosen: solution %d, frequencies [", fit.chosen + 1);
    for (std::size_t j = 0; j < c.frequency_hz.size(); ++j) {
      std::printf("%s%.10g", j ? ", " : "", c.frequency_hz[j]);
    }
    std::printf("] Hz, max relative residual %.3g\n", c.max_relative_error);
  } else {
    std::printf("no solution satisfies the rule; none chosen\n");
    return 1;
  }
  return 0;
}

}  // namespace amdtdc::cli
