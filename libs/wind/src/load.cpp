#include "amdtdc/wind/load.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "amdtdc/common/csv.hpp"
#include "amdtdc/common/error.hpp"
#include "checks.hpp"

namespace amdtdc::wind {
namespace {

// Relative to sim.dt_s: row k must sit at k·dt within a millionth of a step, so that a load
// file is never applied one sample off, however long it is.
constexpr double kStepTolerance = 1e-6;

void CheckLoadInputs(const KaimalParams& kaimal, const LoadParams& load, double dt_s, int floors) {
  internal::RequireNonNegative("wind.shear_velocity_mps", kaimal.shear_velocity_mps);
  internal::RequirePositive("wind.mean_speed_mps", kaimal.mean_speed_mps);
  internal::RequirePositive("wind.height_m", kaimal.height_m);
  internal::RequirePositive("wind.air_density_kg_m3", load.air_density_kg_m3);
  internal::RequirePositive("wind.force_coefficient", load.force_coefficient);
  internal::RequirePositive("wind.area_m2", load.area_m2);
  internal::RequirePositive("sim.dt_s", dt_s);
  internal::RequireAtLeastOne("floors", floors);
}

// ReadNumericCsv does not report where the header is; it is the first line that is neither
// blank nor a comment, found by the same rule.
int HeaderLine(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first != std::string::npos && line[first] != '#') return line_no;
  }
  return 0;
}

std::string ColumnCountExpectation(int floors) {
  if (floors == 1) return "expected 1 (the building has one floor)";
  return "expected 1 (same load on every floor) or " + std::to_string(floors) +
         " (one per floor, bottom to top)";
}

void CheckTimeColumn(const NumericTable& table, const std::string& file, double dt_s) {
  const std::string dt_text = "sim.dt_s = " + internal::Shortest(dt_s) + " s";
  const double tolerance = kStepTolerance * dt_s;
  const std::size_t rows = table.rows();
  if (rows < 2) {
    throw InputError(file + ": has " + std::to_string(rows) +
                     (rows == 1 ? " data row" : " data rows") +
                     ": expected at least 2 (t_s = 0 and one step of " + dt_text + ")");
  }
  auto where = [&](std::size_t r) { return Where(file, table.line_of_row[r]); };
  const double t0 = table.at(0, 0);
  if (std::abs(t0) > tolerance) {
    throw InputError(where(0) + "t_s = " + internal::Shortest(t0) +
                     ": expected 0 (the first row is step 0)");
  }
  const double step = table.at(1, 0) - t0;
  if (std::abs(step - dt_s) > tolerance) {
    throw InputError(where(1) + "t_s = " + internal::Shortest(table.at(1, 0)) + ": step " +
                     internal::Sig(step) + " s does not match " + dt_text);
  }
  for (std::size_t r = 2; r < rows; ++r) {
    const double t = table.at(r, 0);
    const double expected = static_cast<double>(r) * dt_s;
    if (std::abs(t - expected) > tolerance) {
      throw InputError(where(r) + "t_s = " + internal::Shortest(t) + ": expected " +
                       internal::Sig(expected) + " (uniform step of " + dt_text + ")");
    }
  }
}

}  // namespace

WindLoad::WindLoad(std::vector<double> values, int columns, bool periodic, double dt_s)
    : values_(std::move(values)), columns_(columns), periodic_(periodic), dt_s_(dt_s) {
  if (columns < 1) throw std::invalid_argument("WindLoad: columns < 1");
  if (values_.empty() || values_.size() % static_cast<std::size_t>(columns) != 0) {
    throw std::invalid_argument("WindLoad: " + std::to_string(values_.size()) +
                                " values do not form whole rows of " + std::to_string(columns));
  }
  if (!(dt_s > 0.0)) throw std::invalid_argument("WindLoad: dt_s must be > 0");
  rows_ = static_cast<std::int64_t>(values_.size() / static_cast<std::size_t>(columns));
}

WindLoad::WindLoad(std::vector<double> values, std::vector<double> profile, bool periodic,
                   double dt_s)
    : WindLoad(std::move(values), 1, periodic, dt_s) {
  if (profile.empty()) throw std::invalid_argument("WindLoad: empty profile");
  for (double p : profile) {
    if (!std::isfinite(p)) throw std::invalid_argument("WindLoad: non-finite profile value");
  }
  profile_ = std::move(profile);
}

double WindLoad::RampScale(std::int64_t k) const {
  return 0.5 * (1.0 - std::cos(std::numbers::pi * static_cast<double>(k) / static_cast<double>(ramp_steps_)));
}

double WindForce(double v_fluct_mps, double mean_speed_mps, const LoadParams& p) {
  const double rho_c_a = p.air_density_kg_m3 * p.force_coefficient * p.area_m2;
  return rho_c_a * (mean_speed_mps * v_fluct_mps + 0.5 * v_fluct_mps * v_fluct_mps);
}

WindLoad GenerateKaimalLoad(const KaimalParams& kaimal, const SpectralParams& spectral,
                            const LoadParams& load, double dt_s, std::uint64_t seed, int floors,
                            bool independent_floors) {
  CheckLoadInputs(kaimal, load, dt_s, floors);
  const int histories = independent_floors ? floors : 1;
  const auto n = static_cast<std::int64_t>(spectral.n_frequencies);
  if (n * histories > std::numeric_limits<int>::max()) {
    throw InputError("wind.n_frequencies = " + std::to_string(n) + ": too many phases for " +
                     std::to_string(histories) + " independent floors");
  }
  const std::vector<double> amplitudes =
      Amplitudes(spectral, [&kaimal](double omega) { return KaimalPsd(omega, kaimal); });
  // One generator for all floors: floor f takes draws f·N .. (f+1)·N − 1, so floor 0 of an
  // independent load is the shared load of the same seed.
  const std::vector<double> all_phases = RandomPhases(static_cast<int>(n * histories), seed);

  std::vector<double> values;
  const auto columns = static_cast<std::size_t>(histories);
  std::size_t m = 0;
  for (std::size_t h = 0; h < columns; ++h) {
    const auto first = all_phases.begin() + static_cast<std::ptrdiff_t>(h) * n;
    const std::vector<double> phases(first, first + n);
    const std::vector<double> v = SynthesizeFft(spectral, amplitudes, phases, dt_s);
    if (h == 0) {
      m = v.size();
      values.resize(2 * m * columns);
    }
    // v(t + T0) = −v(t), but F is not odd in v, so both halves of 2 T0 are stored.
    for (std::size_t p = 0; p < m; ++p) {
      values[p * columns + h] = WindForce(v[p], kaimal.mean_speed_mps, load);
      values[(p + m) * columns + h] = WindForce(-v[p], kaimal.mean_speed_mps, load);
    }
  }
  return WindLoad(std::move(values), histories, /*periodic=*/true, dt_s);
}

WindLoad ReadWindCsv(const std::filesystem::path& path, int floors, double dt_s) {
  internal::RequireAtLeastOne("floors", floors);
  internal::RequirePositive("sim.dt_s", dt_s);
  const std::string file = path.string();
  const NumericTable table = ReadNumericCsv(path);
  if (table.columns[0] != "t_s") {
    throw InputError(Where(file, HeaderLine(path)) + "header column 1 = '" + table.columns[0] +
                     "': expected 't_s'");
  }
  const auto force_columns = static_cast<int>(table.columns.size()) - 1;
  if (force_columns != 1 && force_columns != floors) {
    throw InputError(file + ": has " + std::to_string(force_columns) +
                     " force columns: " + ColumnCountExpectation(floors));
  }
  CheckTimeColumn(table, file, dt_s);

  const std::size_t rows = table.rows();
  std::vector<double> values;
  values.reserve(rows * static_cast<std::size_t>(force_columns));
  for (std::size_t r = 0; r < rows; ++r) {
    for (int c = 1; c <= force_columns; ++c) values.push_back(table.at(r, c));
  }
  return WindLoad(std::move(values), force_columns, /*periodic=*/false, dt_s);
}

void WriteWindCsv(const std::filesystem::path& path, const WindLoad& load, std::int64_t steps,
                  int floors) {
  if (floors < 1) throw std::invalid_argument("WriteWindCsv: floors < 1");
  const std::vector<double>& profile = load.profile();
  if (!profile.empty() && profile.size() != static_cast<std::size_t>(floors)) {
    throw std::invalid_argument("WriteWindCsv: load has a profile of " +
                                std::to_string(profile.size()) + " floors for " +
                                std::to_string(floors) + " floors");
  }
  if (load.columns() != 1 && load.columns() != floors) {
    throw std::invalid_argument("WriteWindCsv: load has " + std::to_string(load.columns()) +
                                " columns for " + std::to_string(floors) + " floors");
  }
  if (steps < 0 || !load.Covers(steps)) {
    throw std::invalid_argument("WriteWindCsv: load of " + std::to_string(load.rows()) +
                                " rows does not cover " + std::to_string(steps) + " steps");
  }
  std::vector<std::string> header{"t_s"};
  for (int f = 1; f <= floors; ++f) {
    // Appended piecewise: `"f" + std::to_string(f)` trips GCC 12's false -Wrestrict.
    std::string name = "f";
    name += std::to_string(f);
    name += "_n";
    header.push_back(std::move(name));
  }
  CsvWriter writer(path, header);
  std::vector<double> row(header.size());
  std::vector<double> ramped(static_cast<std::size_t>(load.columns()));
  for (std::int64_t k = 0; k < steps; ++k) {
    row[0] = static_cast<double>(k) * load.dt_s();
    const double* forces = load.RampedRow(k, ramped.data());
    for (int f = 0; f < floors; ++f) {
      const auto i = static_cast<std::size_t>(f);
      const double value = forces[load.columns() == 1 ? 0 : f];
      row[i + 1] = profile.empty() ? value : profile[i] * value;
    }
    writer.Row(row);
  }
  writer.Close();
}

}  // namespace amdtdc::wind
