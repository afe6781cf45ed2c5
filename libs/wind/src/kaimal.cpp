#include "amdtdc/wind/kaimal.hpp"

#include <cmath>
#include <numbers>

namespace amdtdc::wind {
namespace {

// S(ω) = c / (1 + a|ω|)^{5/3}: c = S(0) in (m/s)²/(rad/s), a in s/rad.
double PeakDensity(const KaimalParams& p) {
  const double u2 = p.shear_velocity_mps * p.shear_velocity_mps;
  return 0.5 / (2.0 * std::numbers::pi) * 200.0 * u2 * p.height_m / p.mean_speed_mps;
}

double FrequencyScale(const KaimalParams& p) {
  return 50.0 * p.height_m / (2.0 * std::numbers::pi * p.mean_speed_mps);
}

}  // namespace

double KaimalPsd(double omega_rad_s, const KaimalParams& p) {
  const double x = FrequencyScale(p) * std::abs(omega_rad_s);
  return PeakDensity(p) / std::pow(1.0 + x, 5.0 / 3.0);
}

double KaimalBandVariance(double omega_rad_s, const KaimalParams& p) {
  // 2 ∫_0^ω c (1 + aω')^{-5/3} dω' = (3c/a) [1 − (1 + aω)^{-2/3}] and 3c/a = 6 U*².
  // expm1/log1p keep the narrow bands near ω = 0 free of cancellation.
  const double u2 = p.shear_velocity_mps * p.shear_velocity_mps;
  const double x = FrequencyScale(p) * std::abs(omega_rad_s);
  const double band = -6.0 * u2 * std::expm1(-2.0 / 3.0 * std::log1p(x));
  return omega_rad_s < 0.0 ? -band : band;
}

}  // namespace amdtdc::wind
