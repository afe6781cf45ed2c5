#pragma once

#include <cstdint>

#include "amdtdc/config/scenario.hpp"
#include "amdtdc/control/tdc.hpp"
#include "amdtdc/model/building.hpp"
#include "amdtdc/model/discretize.hpp"
#include "amdtdc/sim/plant.hpp"
#include "amdtdc/wind/load.hpp"

namespace amdtdc::sim {

/// Everything a run needs, built once from a scenario and shared read-only by every run and
/// thread (controlled, uncontrolled twin, sweep points).
struct SimSetup {
  model::Building building;
  model::DiscreteModel discrete;
  wind::WindLoad wind;
  ActuatorParams actuator;
  control::TdcParams tdc;  ///< with b̂ resolved
  double b_true_per_kg = 0.0;
  std::int64_t steps = 0;
  double dt_s = 0.0;
  double divergence_factor = 100.0;
  int output_every = 10;
};

/// Builds the building (shear or from matrix CSV files), discretises it, generates or reads
/// the wind, resolves b̂. Throws InputError with file, line and key on anything wrong. b̂ ≤ b/2
/// is refused with the bound printed unless allow_unstable.
SimSetup BuildSetup(const config::Scenario& scenario, bool allow_unstable);

/// b̂ from the gain configuration: bhat, bhat_over_b × b_r, or n / assumed_top_mass (Eq. 27).
double ResolveBhat(const config::GainConfig& gain, double b_true_per_kg, int floors);

/// Throws InputError if b̂ ≤ b/2 (Eq. 26): names the key, the values, the bound and the flag.
void CheckStabilityBound(const config::GainConfig& gain, double bhat_per_kg,
                         double b_true_per_kg);

}  // namespace amdtdc::sim
