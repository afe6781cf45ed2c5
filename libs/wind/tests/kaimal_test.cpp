#include "amdtdc/wind/kaimal.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace amdtdc::wind {
namespace {

constexpr double kPi = std::numbers::pi;

// Eq. 29 written out again, independently of the library's factoring into c and a.
double Equation29(double omega, const KaimalParams& p) {
  const double z_over_v = p.height_m / p.mean_speed_mps;
  return 0.5 * (1.0 / (2.0 * kPi)) * 200.0 * p.shear_velocity_mps * p.shear_velocity_mps *
         z_over_v / std::pow(1.0 + 50.0 * std::abs(omega) * z_over_v / (2.0 * kPi), 5.0 / 3.0);
}

// |S''''(ω)| for ω ≥ 0: S = c (1 + aω)^{-5/3} gives S'''' = c a⁴ (5·8·11·14 / 3⁴)
// (1 + aω)^{-17/3}, positive and decreasing, so its maximum on [lo, hi] is at lo.
double FourthDerivative(double omega, const KaimalParams& p) {
  const double a = 50.0 * p.height_m / (2.0 * kPi * p.mean_speed_mps);
  const double c = Equation29(0.0, p);
  return c * std::pow(a, 4) * (5.0 * 8.0 * 11.0 * 14.0 / 81.0) *
         std::pow(1.0 + a * omega, -17.0 / 3.0);
}

// Two-sided composite Simpson: 2 ∫_lo^hi S dω with `intervals` (even) sub-intervals.
double SimpsonBandVariance(double lo, double hi, int intervals, const KaimalParams& p) {
  const double h = (hi - lo) / intervals;
  double sum = KaimalPsd(lo, p) + KaimalPsd(hi, p);
  for (int i = 1; i < intervals; ++i) sum += (i % 2 ? 4.0 : 2.0) * KaimalPsd(lo + i * h, p);
  return 2.0 * sum * h / 3.0;
}

TEST(KaimalPsd, MatchesEquation29AndIsEven) {
  // Same formula, different order of operations: a few ulps.
  constexpr double kRelTol = 1e-14;
  const KaimalParams p;
  for (double omega : {0.0, 0.01, 0.0767, 1.0, 3.27, 10.0, 100.0, 628.0}) {
    const double expected = Equation29(omega, p);
    EXPECT_NEAR(KaimalPsd(omega, p), expected, kRelTol * expected) << "omega = " << omega;
    EXPECT_EQ(KaimalPsd(-omega, p), KaimalPsd(omega, p));
  }
  // S(0) = 100 U*² z / (2π V̄) for the defaults: 100 · 4 · 17.5 / (40π).
  EXPECT_NEAR(KaimalPsd(0.0, p), 7000.0 / (40.0 * kPi), kRelTol * 56.0);
}

TEST(KaimalBandVariance, EqualsNumericIntegralOfPsdOverEachBand) {
  const KaimalParams p;
  // Sub-bands: the spectrum varies on the scale 1/a ≈ 0.14 rad/s near 0 and slowly above,
  // so each band gets its own step.
  struct Band {
    double lo, hi;
    int intervals;
  };
  for (const Band& b : {Band{0.0, 0.5, 20000}, Band{0.5, 5.0, 20000}, Band{5.0, 100.0, 20000},
                        Band{100.0, 628.3, 20000}}) {
    const double closed = KaimalBandVariance(b.hi, p) - KaimalBandVariance(b.lo, p);
    const double simpson = SimpsonBandVariance(b.lo, b.hi, b.intervals, p);
    // Simpson's error bound 2 · (hi − lo) h⁴ / 180 · max|S''''| (max at lo), plus summation
    // rounding of ~intervals ulps of the result.
    const double h = (b.hi - b.lo) / b.intervals;
    const double bound = 2.0 * (b.hi - b.lo) * std::pow(h, 4) / 180.0 * FourthDerivative(b.lo, p);
    const double rounding = b.intervals * std::numeric_limits<double>::epsilon() * simpson;
    EXPECT_NEAR(closed, simpson, bound + rounding) << "band [" << b.lo << ", " << b.hi << "]";
  }
}

TEST(KaimalBandVariance, TotalIsSixShearVelocitySquared) {
  // expm1/log1p of the closed form: a few ulps of 6 U*².
  constexpr double kRelTol = 1e-14;
  for (double u_star : {0.5, 2.0, 3.1}) {
    KaimalParams p;
    p.shear_velocity_mps = u_star;
    const double total = 6.0 * u_star * u_star;
    EXPECT_NEAR(KaimalBandVariance(std::numeric_limits<double>::infinity(), p), total,
                kRelTol * total);
    // The tail beyond ω is 6U*² (1 + aω)^{-2/3}: 0.4 % of the total lies above 628 rad/s for
    // the defaults, so the simulated band carries 99.6 % of σ_v².
    const double a = 50.0 * p.height_m / (2.0 * kPi * p.mean_speed_mps);
    EXPECT_NEAR(KaimalBandVariance(628.0, p), total * (1.0 - std::pow(1.0 + a * 628.0, -2.0 / 3.0)),
                kRelTol * total);
  }
  EXPECT_EQ(KaimalBandVariance(0.0, KaimalParams{}), 0.0);
}

TEST(KaimalBandVariance, IsAccurateForNarrowBandsNearZero) {
  // For aω ≪ 1, 2 ∫_0^ω S ≈ 2 S(0) ω (1 − (5/6) aω); the relative error of that expansion is
  // O((aω)²) ≈ 1e-18 at ω = 1e-10, so the closed form must match to rounding.
  constexpr double kRelTol = 1e-12;
  const KaimalParams p;
  const double omega = 1e-10;
  const double a = 50.0 * p.height_m / (2.0 * kPi * p.mean_speed_mps);
  const double expected = 2.0 * KaimalPsd(0.0, p) * omega * (1.0 - 5.0 / 6.0 * a * omega);
  EXPECT_NEAR(KaimalBandVariance(omega, p), expected, kRelTol * expected);
}

}  // namespace
}  // namespace amdtdc::wind
