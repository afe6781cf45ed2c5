#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "amdtdc/control/tdc.hpp"
#include "amdtdc/model/building.hpp"
#include "amdtdc/wind/load.hpp"

namespace amdtdc::config {

/// Where a value came from, for error messages: a scenario file and line, or `--set`.
struct Location {
  std::string file;
  int line = 0;
  std::string Prefix() const;  ///< "file:line: " / "--set: "
};

struct BuildingConfig {
  /// Shear building (both lists set) or general building from matrices (both paths set).
  std::vector<double> floor_mass_kg;
  std::vector<double> story_stiffness_n_per_m;
  std::filesystem::path mass_matrix_csv;       ///< resolved against the scenario's folder
  std::filesystem::path stiffness_matrix_csv;  ///< resolved against the scenario's folder
  model::DampingSpec damping;
  bool is_shear() const { return mass_matrix_csv.empty(); }
};

struct WindConfig {
  enum class Source { kKaimal, kCsv };
  Source source = Source::kKaimal;
  std::filesystem::path csv;  ///< resolved against the scenario's folder
  Location csv_location;
  std::uint64_t seed = 1;
  bool independent_floors = false;  ///< `wind.floors: same | independent`
  wind::KaimalParams kaimal;
  wind::SpectralParams spectral;
  wind::LoadParams load;
  /// Raised-cosine onset of the load, s; default 10 for generated wind, 0 for a CSV load.
  double ramp_s = 10.0;
};

/// How b̂ is given: exactly one of `bhat` (1/kg), `bhat_over_b`, `assumed_top_mass_kg`
/// (b̂ = n / m_n, Eq. 27).
struct GainConfig {
  enum class Kind { kBhat, kRatio, kAssumedTopMass };
  Kind kind = Kind::kRatio;
  double value = 5.0;
  Location location;
};

struct ControllerConfig {
  GainConfig gain;
  double ref_freq_hz = 0.1;
  double ref_damping = 1.0;
  control::TdeMode tde = control::TdeMode::kAligned;
};

struct ActuatorConfig {
  double force_limit_n = std::numeric_limits<double>::infinity();
};

struct SimConfig {
  double dt_s = 0.001;
  double duration_s = 600.0;
  int actuation_delay_steps = 0;
  /// A run is diverged (and stopped) when |top accel| or |top disp| exceeds this factor times
  /// the uncontrolled twin's peak, or becomes non-finite.
  double divergence_factor = 100.0;
  int output_every = 10;  ///< timeseries.csv keeps every n-th step
  std::int64_t steps() const;
};

/// A validated scenario. Every value has been range-checked; cross-field checks that need the
/// building (b̂ against b/2) happen where the building is built.
struct Scenario {
  std::filesystem::path file;  ///< the scenario file, empty for defaults
  BuildingConfig building;
  WindConfig wind;
  ControllerConfig controller;
  ActuatorConfig actuator;
  SimConfig sim;
  std::string Describe() const;  ///< effective configuration, YAML, for logs and summaries
};

/// One `--set key=value` override; value is YAML (`5`, `[1, 2]`, `csv`).
struct Override {
  std::string key;
  std::string value;
};

/// Parses "key=value". Throws InputError naming `--set` when there is no '='.
Override ParseOverride(const std::string& text);

/// Loads and validates a scenario file, then applies overrides in order. Setting one of the
/// b̂ keys with --set replaces the b̂ key of the file. Throws InputError with file, line, key,
/// value and what is expected; unknown keys are errors (with a suggestion when close).
Scenario LoadScenario(const std::filesystem::path& file, const std::vector<Override>& overrides);

/// The known keys, dotted, with their descriptions (for docs and --help).
struct KeyInfo {
  const char* key;
  const char* meaning;
};
const std::vector<KeyInfo>& KnownKeys();

}  // namespace amdtdc::config
