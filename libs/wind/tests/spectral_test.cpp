#include "amdtdc/wind/spectral.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstring>
#include <numbers>
#include <random>
#include <unsupported/Eigen/FFT>

#include "amdtdc/common/error.hpp"
#include "amdtdc/wind/kaimal.hpp"

namespace amdtdc::wind {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDt = 0.001;
// Synthesis tolerance: FFT and direct sum differ by rounding only (~1e-13 of max|v| for
// M = 81920: ~log2 M ulps in the FFT, ulps of arguments up to ω t ≈ 2.6e3 rad in the sum).
constexpr double kSynthesisRelTol = 1e-9;

double MaxAbs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

std::vector<double> KaimalAmplitudes(const SpectralParams& p) {
  const KaimalParams kaimal;
  return Amplitudes(p, [&kaimal](double omega) { return KaimalPsd(omega, kaimal); });
}

std::string MessageOf(const SpectralParams& p, double dt_s) {
  try {
    SynthesizeFft(p, std::vector<double>(p.n_frequencies, 1.0),
                  std::vector<double>(p.n_frequencies, 0.0), dt_s);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The paper case (N = 8192, T0 = 81.92 s, M = 81920), synthesised once for the tests below.
struct PaperCase {
  SpectralParams params;
  std::vector<double> amplitudes;
  std::vector<double> phases;
  std::vector<double> v;  // one half period, p = 0..M−1
};

const PaperCase& Paper() {
  static const PaperCase c = [] {
    PaperCase pc;
    pc.amplitudes = KaimalAmplitudes(pc.params);
    pc.phases = RandomPhases(pc.params.n_frequencies, 20240517);
    pc.v = SynthesizeFft(pc.params, pc.amplitudes, pc.phases, kDt);
    return pc;
  }();
  return c;
}

// Mean square over one full period 2 T0, using v(t + T0) = −v(t) for the second half.
double FullPeriodMeanSquare(const std::vector<double>& half) {
  double sum = 0.0;
  for (double x : half) sum += x * x;
  return 2.0 * sum / (2.0 * static_cast<double>(half.size()));
}

double MidpointVariance(const SpectralParams& p) {
  const KaimalParams kaimal;
  double sum = 0.0;
  for (int k = 0; k < p.n_frequencies; ++k) {
    sum += 2.0 * KaimalPsd((k + 0.5) * p.d_omega(), kaimal) * p.d_omega();
  }
  return sum;
}

TEST(SpectralParams, PaperPeriodGivesPaperFrequencyStepAndBand) {
  const SpectralParams p;
  // The paper rounds Δω to 0.0767 rad/s and N Δω to 628 rad/s.
  EXPECT_NEAR(p.d_omega(), 0.0767, 5e-5);
  EXPECT_NEAR(p.n_frequencies * p.d_omega(), 628.0, 0.5);
  EXPECT_DOUBLE_EQ(p.d_omega(), 2.0 * kPi / 81.92);
}

TEST(Amplitudes, AreRootTwoTimesRootTwoSDeltaOmegaAtMidpoints) {
  SpectralParams p;
  p.n_frequencies = 4;
  p.period_s = 2.0 * kPi;  // Δω = 1 rad/s, ω_k = 0.5, 1.5, 2.5, 3.5
  const std::vector<double> a = Amplitudes(p, [](double omega) { return omega * omega; });
  ASSERT_EQ(a.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    const double omega = k + 0.5;
    // Two square roots and a product: a few ulps.
    EXPECT_NEAR(a[k], 2.0 * omega, 1e-15 * 2.0 * omega) << "k = " << k;
  }
}

TEST(Amplitudes, RejectsNegativeSpectrumNamingTheFrequency) {
  SpectralParams p;
  p.n_frequencies = 2;
  p.period_s = 2.0 * kPi;
  try {
    Amplitudes(p, [](double omega) { return omega > 1.0 ? -1.0 : 1.0; });
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "wind spectrum S(1.5 rad/s) = -1: must be finite and >= 0");
  }
}

TEST(RandomPhases, AreTop53BitsOfMt19937_64TimesTwoPi) {
  const std::vector<double> phases = RandomPhases(1000, 7);
  std::mt19937_64 reference(7);
  for (double phi : phases) {
    const double expected = static_cast<double>(reference() >> 11) * 0x1p-53 * (2.0 * kPi);
    ASSERT_EQ(phi, expected);
    ASSERT_GE(phi, 0.0);
    ASSERT_LT(phi, 2.0 * kPi);
  }
}

TEST(RandomPhases, SameSeedGivesSameBitsDifferentSeedDiffers) {
  const std::vector<double> a = RandomPhases(8192, 42);
  const std::vector<double> b = RandomPhases(8192, 42);
  const std::vector<double> c = RandomPhases(8192, 43);
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  EXPECT_NE(a, c);
}

TEST(SynthesizeFft, EqualsDirectSumOnSmallCase) {
  SpectralParams p;
  p.n_frequencies = 64;
  p.period_s = 256 * kDt;  // M = 256 = 4 N
  const std::vector<double> a = KaimalAmplitudes(p);
  const std::vector<double> phi = RandomPhases(p.n_frequencies, 1);
  const std::vector<double> fft = SynthesizeFft(p, a, phi, kDt);
  const std::vector<double> direct = SynthesizeDirect(p, a, phi, kDt, 256);
  ASSERT_EQ(fft.size(), 256u);
  const double tol = kSynthesisRelTol * MaxAbs(direct);
  for (std::size_t i = 0; i < fft.size(); ++i) ASSERT_NEAR(fft[i], direct[i], tol) << "p = " << i;
}

TEST(SynthesizeFft, EqualsDirectSumAtTheNyquistLimitMEqualsTwoN) {
  SpectralParams p;
  p.n_frequencies = 128;
  p.period_s = 256 * kDt;  // M = 2N: the highest frequency (2N−1)/(2M) cycles/sample < ½
  const std::vector<double> a = KaimalAmplitudes(p);
  const std::vector<double> phi = RandomPhases(p.n_frequencies, 2);
  const std::vector<double> fft = SynthesizeFft(p, a, phi, kDt);
  const std::vector<double> direct = SynthesizeDirect(p, a, phi, kDt, 256);
  const double tol = kSynthesisRelTol * MaxAbs(direct);
  for (std::size_t i = 0; i < fft.size(); ++i) ASSERT_NEAR(fft[i], direct[i], tol) << "p = " << i;
}

TEST(SynthesizeFft, EqualsDirectSumWhenSampleCountHasLargePrimeFactor) {
  // M = 257 and 2·4099 are handled by the chirp-z (Bluestein) path, not kissfft's O(M p)
  // generic butterfly.
  for (int m : {257, 8198}) {
    SpectralParams p;
    p.n_frequencies = m / 4;
    p.period_s = m * kDt;
    const std::vector<double> a = KaimalAmplitudes(p);
    const std::vector<double> phi = RandomPhases(p.n_frequencies, 3);
    const std::vector<double> fft = SynthesizeFft(p, a, phi, kDt);
    const std::vector<double> direct = SynthesizeDirect(p, a, phi, kDt, m);
    ASSERT_EQ(fft.size(), static_cast<std::size_t>(m));
    const double tol = kSynthesisRelTol * MaxAbs(direct);
    for (int i = 0; i < m; ++i) ASSERT_NEAR(fft[i], direct[i], tol) << "M = " << m << " p = " << i;
  }
}

TEST(SynthesizeFft, EqualsDirectSumOverOneFullPeriodOnMediumCase) {
  // N = 1024, M = 4096: every sample of 2 T0, the second half through anti-periodicity.
  SpectralParams p;
  p.n_frequencies = 1024;
  p.period_s = 4096 * kDt;
  const std::vector<double> a = KaimalAmplitudes(p);
  const std::vector<double> phi = RandomPhases(p.n_frequencies, 4);
  const std::vector<double> fft = SynthesizeFft(p, a, phi, kDt);
  const std::vector<double> direct = SynthesizeDirect(p, a, phi, kDt, 2 * 4096);
  const double tol = kSynthesisRelTol * MaxAbs(direct);
  for (std::size_t i = 0; i < 4096; ++i) {
    ASSERT_NEAR(fft[i], direct[i], tol) << "p = " << i;
    ASSERT_NEAR(-fft[i], direct[i + 4096], tol) << "p = " << i + 4096;
  }
}

TEST(SynthesizeFft, EqualsDirectSumOnPaperCaseForFirstSamples) {
  const PaperCase& c = Paper();
  ASSERT_EQ(c.v.size(), 81920u);
  constexpr std::int64_t kCount = 3000;
  const std::vector<double> direct =
      SynthesizeDirect(c.params, c.amplitudes, c.phases, kDt, kCount);
  const double tol = kSynthesisRelTol * MaxAbs(c.v);
  for (std::int64_t i = 0; i < kCount; ++i) ASSERT_NEAR(c.v[i], direct[i], tol) << "p = " << i;
}

TEST(SynthesizeDirect, IsAntiperiodicWithPeriodT0) {
  SpectralParams p;
  p.n_frequencies = 64;
  p.period_s = 256 * kDt;
  const std::vector<double> a = KaimalAmplitudes(p);
  const std::vector<double> phi = RandomPhases(p.n_frequencies, 5);
  const std::vector<double> v = SynthesizeDirect(p, a, phi, kDt, 512);
  // ω_k T0 = (2k + 1) π exactly; only the rounding of ω t (≤ 800 rad here) is left.
  const double tol = 1e-12 * MaxAbs(v);
  for (int i = 0; i < 256; ++i) ASSERT_NEAR(v[i + 256], -v[i], tol) << "p = " << i;
}

TEST(SynthesizeFft, FullPeriodVarianceEqualsMidpointSumWhateverThePhases) {
  // Over 2M samples, Σ_p cos(π m p / M + c) = 0 unless m ≡ 0 (mod 2M). Cross terms of v²
  // have m = 2(k − j) ≠ 0 and m = 2(k + j + 1) ≤ 4N − 2 < 2M (since M ≥ 2N), so the sample
  // mean square is exactly Σ_k A_k²/2 = Σ_k 2 S(ω_k) Δω (and the sample mean exactly 0) for
  // any phases; what is left is rounding (~1e-14 relative), hence 1e-10.
  constexpr double kRelTol = 1e-10;
  const PaperCase& c = Paper();
  const double target = MidpointVariance(c.params);
  for (std::uint64_t seed : {1u, 2u, 99u}) {
    const std::vector<double> v =
        SynthesizeFft(c.params, c.amplitudes, RandomPhases(c.params.n_frequencies, seed), kDt);
    EXPECT_NEAR(FullPeriodMeanSquare(v), target, kRelTol * target) << "seed = " << seed;
  }
  EXPECT_NEAR(FullPeriodMeanSquare(c.v), target, kRelTol * target);
}

TEST(SynthesizeFft, FullPeriodVarianceIsWithinMidpointErrorOfBandIntegral) {
  const PaperCase& c = Paper();
  const KaimalParams kaimal;
  const double d_omega = c.params.d_omega();
  const double variance = FullPeriodMeanSquare(c.v);
  const double band = KaimalBandVariance(c.params.n_frequencies * d_omega, kaimal);
  // Midpoint rule on each bin [kΔω, (k+1)Δω]: |∫ S − Δω S(ω_k)| ≤ Δω³/24 max|S''|, doubled
  // for the two-sided ∫_{−NΔω}^{NΔω}. S = c (1 + aω)^{-5/3} gives S'' = (40/9) c a²
  // (1 + aω)^{-11/3}, positive and decreasing for ω > 0, so the bin's maximum is at its left
  // end (at 0+ for k = 0).
  const double a = 50.0 * kaimal.height_m / (2.0 * kPi * kaimal.mean_speed_mps);
  const double s0 = KaimalPsd(0.0, kaimal);
  double bound = 0.0;
  for (int k = 0; k < c.params.n_frequencies; ++k) {
    const double s2 = 40.0 / 9.0 * s0 * a * a * std::pow(1.0 + a * k * d_omega, -11.0 / 3.0);
    bound += 2.0 * std::pow(d_omega, 3) / 24.0 * s2;
  }
  // The sample variance equals the midpoint sum to 1e-10 relative (test above).
  EXPECT_NEAR(variance, band, bound + 1e-10 * band);
  // S is convex, so the midpoint rule underestimates: the sharp peak at ω = 0 (width
  // 1/a ≈ 0.14 rad/s ≈ 2 Δω) costs about 1.2 % of the band variance.
  EXPECT_LT(variance, band);
}

// Normalised DFT coefficients of one full period 2 T0 (2M samples): cosine k, frequency
// (2k + 1)/(2M) cycles per sample, lands exactly in bin 2k + 1 with coefficient A_k e^{iφ_k}/2.
std::vector<std::complex<double>> FullPeriodSpectrum(const std::vector<double>& half) {
  const std::size_t m = half.size();
  std::vector<std::complex<double>> full(2 * m);
  for (std::size_t i = 0; i < m; ++i) {
    full[i] = half[i];
    full[i + m] = -half[i];
  }
  std::vector<std::complex<double>> out(2 * m);
  Eigen::FFT<double> fft;
  fft.fwd(out.data(), full.data(), static_cast<Eigen::Index>(2 * m));
  for (auto& x : out) x /= static_cast<double>(2 * m);
  return out;
}

TEST(SynthesizeFft, FullPeriodPeriodogramRecoversSpectrumAtEveryFrequency) {
  // Power |A_k/2|² = S(ω_k) Δω on each of ±ω_k, so Ŝ_k = |X_{2k+1}|² / Δω. S spans six
  // decades (S(0)/S(628) ≈ 1e6); FFT rounding relative to max|v| stays ~1e-13 of the smallest
  // amplitude, hence 1e-9 relative per frequency.
  constexpr double kRelTol = 1e-9;
  const PaperCase& c = Paper();
  const KaimalParams kaimal;
  const double d_omega = c.params.d_omega();
  const std::vector<std::complex<double>> x = FullPeriodSpectrum(c.v);
  double max_coefficient = 0.0;
  for (const auto& xi : x) max_coefficient = std::max(max_coefficient, std::abs(xi));
  for (int k = 0; k < c.params.n_frequencies; ++k) {
    const double s = KaimalPsd((k + 0.5) * d_omega, kaimal);
    const double estimate = std::norm(x[2 * k + 1]) / d_omega;
    ASSERT_NEAR(estimate, s, kRelTol * s) << "k = " << k;
    // Anti-periodicity makes every even bin vanish algebraically.
    ASSERT_LT(std::abs(x[2 * k]), 1e-12 * max_coefficient) << "bin " << 2 * k;
  }
}

TEST(SynthesizeFft, SpectrumFallsOffAsMinusFiveThirdsInInertialRange) {
  // Least-squares slope of ln Ŝ against ln ω over 10–100 rad/s. The exact local slope is
  // −(5/3) aω/(1 + aω) (a ≈ 7 s), −1.643 at 10 and −1.664 at 100 rad/s; the linearly spaced
  // bins weight the upper end, giving −1.6595: within 0.01 of −5/3.
  constexpr double kSlopeTol = 0.01;
  const PaperCase& c = Paper();
  const double d_omega = c.params.d_omega();
  const std::vector<std::complex<double>> x = FullPeriodSpectrum(c.v);
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  int count = 0;
  for (int k = 0; k < c.params.n_frequencies; ++k) {
    const double omega = (k + 0.5) * d_omega;
    if (omega < 10.0 || omega > 100.0) continue;
    const double lx = std::log(omega);
    const double ly = std::log(std::norm(x[2 * k + 1]) / d_omega);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
    ++count;
  }
  ASSERT_GT(count, 1000);
  const double slope = (count * sxy - sx * sy) / (count * sxx - sx * sx);
  EXPECT_NEAR(slope, -5.0 / 3.0, kSlopeTol);
}

TEST(SynthesizeFft, RejectsPeriodThatIsNotWholeNumberOfSteps) {
  SpectralParams p;
  p.period_s = 81.9205;
  EXPECT_EQ(MessageOf(p, kDt),
            "wind.period_s = 81.9205: wind.period_s / sim.dt_s = 81920.5 must be an integer "
            "(choose a period that is a whole number of control periods)");
}

TEST(SynthesizeFft, RejectsTooFewSamplesPerPeriod) {
  SpectralParams p;
  p.period_s = 8.0;
  EXPECT_EQ(MessageOf(p, kDt),
            "wind.period_s = 8: M = wind.period_s / sim.dt_s = 8000 < 2·wind.n_frequencies = "
            "16384: increase wind.period_s or reduce wind.n_frequencies");
}

TEST(SynthesizeFft, RejectsNonPositiveStepAndPeriod) {
  SpectralParams p;
  EXPECT_EQ(MessageOf(p, 0.0), "sim.dt_s = 0: must be finite and > 0");
  p.period_s = -1.0;
  EXPECT_EQ(MessageOf(p, kDt), "wind.period_s = -1: must be finite and > 0");
  p = SpectralParams{};
  p.n_frequencies = 0;
  EXPECT_EQ(MessageOf(p, kDt), "wind.n_frequencies = 0: must be >= 1");
}

}  // namespace
}  // namespace amdtdc::wind
