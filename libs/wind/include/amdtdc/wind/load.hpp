#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "amdtdc/wind/kaimal.hpp"
#include "amdtdc/wind/spectral.hpp"

namespace amdtdc::wind {

/// Constants of the wind load (paper Eq. 28), not given in the paper: air density 1.225 kg/m³
/// (ISA sea level), force coefficient C = 1.3 (rectangular plan), tributary area per floor
/// 35 m² (3.5 m story × 10 m width). The mean speed is KaimalParams::mean_speed_mps.
struct LoadParams {
  double air_density_kg_m3 = 1.225;
  double force_coefficient = 1.3;
  double area_m2 = 35.0;
};

/// Eq. 28 without the static term: F = ρ C A V̄ v' + ½ ρ C A v'², newtons.
double WindForce(double v_fluct_mps, double mean_speed_mps, const LoadParams& p);

/// A wind load history: force on each floor (N) at every control step k (t_k = k dt).
/// Stored as rows of `columns()` values. Without a profile (Kaimal and CSV loads), one column
/// means the same load on every floor and n columns one per floor, bottom to top. With a
/// profile (the across-wind load) there is one column g(t) and floor i (0-based) gets
/// profile()[i] · g(t): Row() and RampedRow() give g, At() the floor's force.
/// A generated load is periodic (it repeats every `rows()` steps); a load read from CSV is
/// not, and steps past its end are an error caught when the run is configured.
class WindLoad {
 public:
  WindLoad() = default;
  WindLoad(std::vector<double> values, int columns, bool periodic, double dt_s);
  /// One history g (`values`, one per step) applied to floor i as profile[i] · g; profile
  /// bottom to top, one finite value per floor, not empty.
  WindLoad(std::vector<double> values, std::vector<double> profile, bool periodic, double dt_s);

  int columns() const { return columns_; }
  /// Per-floor factors of the single column, bottom to top; empty when the columns are the
  /// floors' forces themselves.
  const std::vector<double>& profile() const { return profile_; }
  std::int64_t rows() const { return rows_; }
  bool periodic() const { return periodic_; }
  double dt_s() const { return dt_s_; }
  /// Whether steps 0..steps−1 are available.
  bool Covers(std::int64_t steps) const { return periodic_ || steps <= rows_; }
  /// Pointer to the `columns()` forces at step k (k ≥ 0; k < rows() unless periodic).
  const double* Row(std::int64_t k) const {
    std::int64_t r = periodic_ ? k % rows_ : k;
    return values_.data() + r * columns_;
  }
  /// Force on floor `floor` (0-based; < profile().size() with a profile) at step k, without
  /// the onset ramp.
  double At(std::int64_t k, int floor) const {
    const double value = Row(k)[columns_ == 1 ? 0 : floor];
    return profile_.empty() ? value : profile_[static_cast<std::size_t>(floor)] * value;
  }

  /// Raised-cosine onset over the first `steps` steps: the load is scaled by
  /// ½(1 − cos(π k / steps)) for k < steps, so that a run from rest does not start with a jump
  /// of the wind force at t = 0. 0 (the default) applies the load as it is.
  void set_ramp_steps(std::int64_t steps) { ramp_steps_ = steps > 0 ? steps : 0; }
  std::int64_t ramp_steps() const { return ramp_steps_; }
  /// The forces at step k with the onset ramp: Row(k) itself once the ramp is over, otherwise
  /// `buffer` (columns() values) filled with the scaled row.
  const double* RampedRow(std::int64_t k, double* buffer) const {
    const double* row = Row(k);
    if (k >= ramp_steps_) return row;
    const double scale = RampScale(k);
    for (int c = 0; c < columns_; ++c) buffer[c] = scale * row[c];
    return buffer;
  }

 private:
  std::vector<double> values_;
  std::vector<double> profile_;
  int columns_ = 1;
  std::int64_t rows_ = 0;
  bool periodic_ = true;
  double dt_s_ = 0.0;
  std::int64_t ramp_steps_ = 0;
  double RampScale(std::int64_t k) const;
};

/// Kaimal + spectral representation wind load at the control period, one full period of the
/// process (2 T0). With `independent_floors` false (the paper) one history is applied to every
/// floor (one column); with true, `floors` histories with independent phases (one generator
/// seeded with `seed`, floors drawn in order bottom to top).
WindLoad GenerateKaimalLoad(const KaimalParams& kaimal, const SpectralParams& spectral,
                            const LoadParams& load, double dt_s, std::uint64_t seed, int floors,
                            bool independent_floors);

/// Reads a wind load CSV: header `t_s` then one force column (applied to every floor) or
/// `floors` columns (bottom to top), newtons; t_s uniform with step dt_s (relative 1e-6),
/// starting at 0. Throws InputError naming the file, the line, the column and the value: bad
/// header, non-numeric or non-finite value, wrong column count, non-uniform or mismatched step.
WindLoad ReadWindCsv(const std::filesystem::path& path, int floors, double dt_s);

/// Writes a load, with its onset ramp, as CSV (header `t_s,f1_n,...`) for `steps` steps, one
/// column per floor (a profiled load as profile()[i] · g, so it needs floors = profile().size()).
/// Throws on I/O failure.
void WriteWindCsv(const std::filesystem::path& path, const WindLoad& load, std::int64_t steps,
                  int floors);

}  // namespace amdtdc::wind
