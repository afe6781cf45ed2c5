#include <charconv>
#include <cmath>
#include <sstream>

#include "amdtdc/common/format.hpp"
#include "amdtdc/config/scenario.hpp"

namespace amdtdc::config {
namespace {

std::string Num(double v) { return FormatYamlNumber(v); }

std::string ListText(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + Num(v[i]);
  return out + "]";
}

}  // namespace

const std::vector<KeyInfo>& KnownKeys() {
  static const std::vector<KeyInfo> keys = {
      {"building.floor_mass_kg", "floor masses, kg, bottom floor first (shear building)"},
      {"building.story_stiffness_n_per_m", "story stiffnesses, N/m, bottom story first"},
      {"building.mass_matrix_csv", "mass matrix file, kg, n×n CSV without header"},
      {"building.stiffness_matrix_csv", "stiffness matrix file, N/m, n×n CSV without header"},
      {"building.damping_ratios", "modal damping ratios, fractions in (0, 1), lowest mode first"},
      {"building.rayleigh_alpha_per_s", "Rayleigh mass coefficient α, 1/s (C = αM + βK)"},
      {"building.rayleigh_beta_s", "Rayleigh stiffness coefficient β, s"},
      {"wind.source", "kaimal (generated) or csv (from wind.csv)"},
      {"wind.csv", "wind load file, relative to the scenario file"},
      {"wind.seed", "seed of the random phases (whole number)"},
      {"wind.floors", "same (one history on every floor, the paper) or independent"},
      {"wind.shear_velocity_mps", "Kaimal shear velocity U*, m/s (default 2)"},
      {"wind.mean_speed_mps", "mean wind speed V̄(z), m/s (default 20)"},
      {"wind.height_m", "reference height z, m (default 17.5)"},
      {"wind.n_frequencies", "number of frequencies N of the spectral representation (8192)"},
      {"wind.period_s", "T0 = 2π/Δω, s (81.92: Δω = 0.0767 rad/s)"},
      {"wind.air_density_kg_m3", "air density ρ, kg/m³ (1.225)"},
      {"wind.force_coefficient", "wind force coefficient C (1.3)"},
      {"wind.area_m2", "tributary area per floor A, m² (35)"},
      {"wind.ramp_s", "raised-cosine onset of the load, s (10 generated, 0 csv)"},
      {"controller.bhat", "b̂ in 1/kg"},
      {"controller.bhat_over_b", "b̂ as a multiple of the true b_r (default 5)"},
      {"controller.assumed_top_mass_kg", "b̂ = n / m_n from an assumed top-floor mass (Eq. 27)"},
      {"controller.ref_freq_hz", "reference model frequency, Hz (0.1)"},
      {"controller.ref_damping", "reference model damping ratio (1.0)"},
      {"controller.tde", "aligned (force acting at the sample, default) or paper (own command)"},
      {"actuator.force_limit_n", "actuator force limit, N (.inf: none)"},
      {"sim.dt_s", "control period and integration step, s (0.001)"},
      {"sim.duration_s", "simulated time, s (600)"},
      {"sim.actuation_delay_steps", "periods between a command and its effect (0)"},
      {"sim.divergence_factor", "stop when the response exceeds this × the uncontrolled peak (100)"},
      {"sim.output_every", "timeseries.csv keeps every n-th step (10)"},
  };
  return keys;
}

std::string Scenario::Describe() const {
  std::ostringstream o;
  o << "building:\n";
  if (building.is_shear()) {
    o << "  floor_mass_kg: " << ListText(building.floor_mass_kg) << "\n";
    o << "  story_stiffness_n_per_m: " << ListText(building.story_stiffness_n_per_m) << "\n";
  } else {
    o << "  mass_matrix_csv: " << building.mass_matrix_csv.string() << "\n";
    o << "  stiffness_matrix_csv: " << building.stiffness_matrix_csv.string() << "\n";
  }
  if (building.damping.kind == model::DampingSpec::Kind::kModalRatios) {
    o << "  damping_ratios: " << ListText(building.damping.modal_ratios) << "\n";
  } else {
    o << "  rayleigh_alpha_per_s: " << Num(building.damping.rayleigh_alpha_per_s) << "\n";
    o << "  rayleigh_beta_s: " << Num(building.damping.rayleigh_beta_s) << "\n";
  }
  o << "wind:\n";
  if (wind.source == WindConfig::Source::kCsv) {
    o << "  source: csv\n  csv: " << wind.csv.string() << "\n";
    o << "  ramp_s: " << Num(wind.ramp_s) << "\n";
  } else {
    o << "  source: kaimal\n  seed: " << wind.seed << "\n";
    o << "  floors: " << (wind.independent_floors ? "independent" : "same") << "\n";
    o << "  shear_velocity_mps: " << Num(wind.kaimal.shear_velocity_mps) << "\n";
    o << "  mean_speed_mps: " << Num(wind.kaimal.mean_speed_mps) << "\n";
    o << "  height_m: " << Num(wind.kaimal.height_m) << "\n";
    o << "  n_frequencies: " << wind.spectral.n_frequencies << "\n";
    o << "  period_s: " << Num(wind.spectral.period_s) << "\n";
    o << "  air_density_kg_m3: " << Num(wind.load.air_density_kg_m3) << "\n";
    o << "  force_coefficient: " << Num(wind.load.force_coefficient) << "\n";
    o << "  area_m2: " << Num(wind.load.area_m2) << "\n";
    o << "  ramp_s: " << Num(wind.ramp_s) << "\n";
  }
  o << "controller:\n";
  switch (controller.gain.kind) {
    case GainConfig::Kind::kBhat: o << "  bhat: "; break;
    case GainConfig::Kind::kRatio: o << "  bhat_over_b: "; break;
    case GainConfig::Kind::kAssumedTopMass: o << "  assumed_top_mass_kg: "; break;
  }
  o << Num(controller.gain.value) << "\n";
  o << "  ref_freq_hz: " << Num(controller.ref_freq_hz) << "\n";
  o << "  ref_damping: " << Num(controller.ref_damping) << "\n";
  o << "  tde: " << (controller.tde == control::TdeMode::kPaper ? "paper" : "aligned") << "\n";
  o << "actuator:\n  force_limit_n: " << Num(actuator.force_limit_n) << "\n";
  o << "sim:\n  dt_s: " << Num(sim.dt_s) << "\n  duration_s: " << Num(sim.duration_s) << "\n";
  o << "  actuation_delay_steps: " << sim.actuation_delay_steps << "\n";
  o << "  divergence_factor: " << Num(sim.divergence_factor) << "\n";
  o << "  output_every: " << sim.output_every << "\n";
  return o.str();
}

}  // namespace amdtdc::config
