#include "amdtdc/wind/across.hpp"

#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "amdtdc/common/error.hpp"
#include "checks.hpp"

namespace amdtdc::wind {
namespace {

constexpr double kPi = std::numbers::pi;

// Band edge in units of f_s: 3B above the peak the Gaussian is e^−9 ≈ 1.2e-4 of its peak and
// the energy beyond it ½ erfc(3) ≈ 1.1e-5 of σ_F², small enough to lose to the cut-off.
double RequiredBandHz(const AcrossParams& p) {
  return SheddingFrequencyHz(p) * (1.0 + 3.0 * p.bandwidth);
}

// At least two frequency bins per B f_s (the e-folding half-width of the peak): coarser, the
// peak is a handful of lines and, for a very low f_s, no line at all.
constexpr double kBinsPerBandwidth = 2.0;

void CheckAcrossInputs(const AcrossParams& p, double dt_s, int floors) {
  internal::RequirePositive("wind.mean_speed_mps", p.mean_speed_mps);
  internal::RequirePositive("wind.height_m", p.height_m);
  internal::RequirePositive("wind.width_m", p.width_m);
  internal::RequirePositive("wind.strouhal", p.strouhal);
  internal::RequirePositive("wind.bandwidth", p.bandwidth);
  internal::RequirePositive("wind.lift_coefficient_rms", p.lift_coefficient_rms);
  internal::RequirePositive("wind.air_density_kg_m3", p.air_density_kg_m3);
  internal::RequireNonNegative("wind.profile_exponent", p.profile_exponent);
  internal::RequirePositive("sim.dt_s", dt_s);
  internal::RequireAtLeastOne("floors", floors);
}

}  // namespace

SpectralParams AcrossSpectralDefaults() {
  SpectralParams s;
  s.n_frequencies = 1024;
  s.period_s = 327.68;
  return s;
}

double SheddingFrequencyHz(const AcrossParams& p) {
  return p.strouhal * p.mean_speed_mps / p.width_m;
}

double AcrossForceRms(const AcrossParams& p, int floors) {
  const double storey_m = p.height_m / static_cast<double>(floors);
  return 0.5 * p.air_density_kg_m3 * p.mean_speed_mps * p.mean_speed_mps * p.lift_coefficient_rms *
         p.width_m * storey_m;
}

double AcrossPsd(double omega_rad_s, const AcrossParams& p, double sigma_f_n) {
  const double f_s = SheddingFrequencyHz(p);
  const double f = std::abs(omega_rad_s) / (2.0 * kPi);
  const double x = (1.0 - f / f_s) / p.bandwidth;
  const double one_sided =
      sigma_f_n * sigma_f_n / (std::sqrt(kPi) * p.bandwidth * f_s) * std::exp(-x * x);
  return one_sided / (4.0 * kPi);
}

double AcrossBandVariance(const AcrossParams& p, const SpectralParams& spectral, double sigma_f_n) {
  const double d_omega = spectral.d_omega();
  double sum = 0.0;
  for (int k = 0; k < spectral.n_frequencies; ++k) {
    sum += 2.0 * AcrossPsd((k + 0.5) * d_omega, p, sigma_f_n) * d_omega;
  }
  return sum;
}

std::vector<double> AcrossProfile(const AcrossParams& p, int floors) {
  std::vector<double> profile(static_cast<std::size_t>(floors));
  for (int i = 1; i <= floors; ++i) {
    profile[static_cast<std::size_t>(i - 1)] =
        std::pow(static_cast<double>(i) / static_cast<double>(floors), p.profile_exponent);
  }
  return profile;
}

void CheckAcrossBand(const AcrossParams& p, const SpectralParams& spectral) {
  internal::RequireAtLeastOne("wind.n_frequencies", spectral.n_frequencies);
  internal::RequirePositive("wind.period_s", spectral.period_s);
  const double f_s = SheddingFrequencyHz(p);
  const std::string f_s_text =
      "f_s = wind.strouhal * wind.mean_speed_mps / wind.width_m = " + internal::Sig(f_s) + " Hz";
  const double step_hz = 1.0 / spectral.period_s;
  const double max_step_hz = p.bandwidth * f_s / kBinsPerBandwidth;
  if (step_hz > max_step_hz) {
    throw InputError(
        "wind.period_s = " + internal::Shortest(spectral.period_s) +
        ": the frequency step 1 / wind.period_s = " + internal::Sig(step_hz) +
        " Hz must be at most wind.bandwidth * f_s / 2 = " + internal::Sig(max_step_hz) +
        " Hz to resolve the shedding peak (" + f_s_text + "): lengthen wind.period_s to at least " +
        internal::Sig(1.0 / max_step_hz) + " s");
  }
  const double band_hz = static_cast<double>(spectral.n_frequencies) / spectral.period_s;
  const double needed_hz = RequiredBandHz(p);
  if (band_hz >= needed_hz) return;
  const double min_n = std::ceil(needed_hz * spectral.period_s);
  const double max_period_s = static_cast<double>(spectral.n_frequencies) / needed_hz;
  throw InputError(
      "wind.n_frequencies = " + std::to_string(spectral.n_frequencies) +
      ": the simulated band wind.n_frequencies / wind.period_s = " + internal::Sig(band_hz) +
      " Hz (wind.period_s = " + internal::Shortest(spectral.period_s) +
      " s) must reach f_s (1 + 3 wind.bandwidth) = " + internal::Sig(needed_hz) + " Hz (" +
      f_s_text + "): raise wind.n_frequencies to at least " + internal::Sig(min_n) +
      " or shorten wind.period_s to at most " + internal::Sig(max_period_s) +
      " s (keeping wind.period_s / sim.dt_s >= 2 wind.n_frequencies)");
}

WindLoad GenerateAcrossLoad(const AcrossParams& p, const SpectralParams& spectral, double dt_s,
                            std::uint64_t seed, int floors) {
  CheckAcrossInputs(p, dt_s, floors);
  CheckAcrossBand(p, spectral);
  const double sigma_f = AcrossForceRms(p, floors);
  // Scaling S by σ_F² / Σ 2 S(ω_k) Δω makes the variance of the synthesised history exactly
  // σ_F² rather than σ_F² less what the Gaussian loses below f = 0 and the midpoint rule.
  const double scale = sigma_f * sigma_f / AcrossBandVariance(p, spectral, sigma_f);
  const std::vector<double> amplitudes =
      Amplitudes(spectral, [&](double omega) { return scale * AcrossPsd(omega, p, sigma_f); });
  const std::vector<double> g =
      SynthesizeFft(spectral, amplitudes, RandomPhases(spectral.n_frequencies, seed), dt_s);
  // The force is linear in g, so the second half of 2 T0 is the first negated exactly.
  const std::size_t m = g.size();
  std::vector<double> values(2 * m);
  for (std::size_t i = 0; i < m; ++i) {
    values[i] = g[i];
    values[i + m] = -g[i];
  }
  return WindLoad(std::move(values), AcrossProfile(p, floors), /*periodic=*/true, dt_s);
}

}  // namespace amdtdc::wind
