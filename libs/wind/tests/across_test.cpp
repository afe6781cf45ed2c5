#include "amdtdc/wind/across.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <numbers>
#include <string>
#include <unsupported/Eigen/FFT>

#include "amdtdc/common/error.hpp"

namespace amdtdc::wind {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDt = 0.001;
constexpr int kFloors = 76;  // 306 m in storeys of 4.03 m
// Sums of ~10⁵–10⁶ rounded terms: far below this.
constexpr double kSumRelTol = 1e-9;

std::string MessageOf(const AcrossParams& p, const SpectralParams& s, double dt_s = kDt) {
  try {
    GenerateAcrossLoad(p, s, dt_s, 1, kFloors);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Composite Simpson over [0, b] with n (even) intervals.
template <typename F>
double Simpson(F&& f, double b, int n) {
  const double h = b / n;
  double sum = f(0.0) + f(b);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * f(i * h);
  return sum * h / 3.0;
}

// The default load, generated once: 2 T0 = 655 360 rows.
const WindLoad& DefaultLoad() {
  static const WindLoad load =
      GenerateAcrossLoad(AcrossParams{}, AcrossSpectralDefaults(), kDt, 2024, kFloors);
  return load;
}

TEST(AcrossParams, DefaultsGiveSheddingFrequencyAndForceOfTheTower) {
  const AcrossParams p;
  // f_s = St U_H / D = 0.1 · 40 / 42; σ_F = ½ ρ U_H² C_L' D h, h = 306/76 m.
  EXPECT_DOUBLE_EQ(SheddingFrequencyHz(p), 0.1 * 40.0 / 42.0);
  const double sigma = 0.5 * 1.225 * 1600.0 * 0.25 * 42.0 * (306.0 / 76.0);
  EXPECT_NEAR(AcrossForceRms(p, kFloors), sigma, 1e-14 * sigma);
  EXPECT_NEAR(sigma, 41430.79, 0.01);
  const SpectralParams s = AcrossSpectralDefaults();
  EXPECT_EQ(s.n_frequencies, 1024);
  EXPECT_EQ(s.period_s, 327.68);
}

TEST(AcrossPsd, IntegratesToTheForceVarianceOverTheBand) {
  const AcrossParams p;
  const SpectralParams s = AcrossSpectralDefaults();
  const double sigma = AcrossForceRms(p, kFloors);
  const double band = s.n_frequencies * s.d_omega();
  // ∫_{−NΔω}^{NΔω} S dω = σ_F² ½(1 + erf(1/B)): all but the Gaussian's tail below f = 0.
  const double expected = sigma * sigma * 0.5 * (1.0 + std::erf(1.0 / p.bandwidth));
  const double integral =
      2.0 * Simpson([&](double w) { return AcrossPsd(w, p, sigma); }, band, 400000);
  EXPECT_NEAR(integral, expected, kSumRelTol * expected);
  EXPECT_NEAR(expected / (sigma * sigma), 1.0, 1.3e-6);
  // The synthesis's midpoint sum: the same within the midpoint rule's error at ω = 0, where
  // S is 1.5e-5 of its peak (h²/24 · S'(0), ~3e-8 of the whole).
  EXPECT_NEAR(AcrossBandVariance(p, s, sigma), expected, 1e-7 * expected);
  // Peak of the one-sided S_F at f_s: σ_F²/(√π B f_s), i.e. 4π times the two-sided S there.
  const double f_s = SheddingFrequencyHz(p);
  EXPECT_NEAR(4.0 * kPi * AcrossPsd(2.0 * kPi * f_s, p, sigma),
              sigma * sigma / (std::sqrt(kPi) * p.bandwidth * f_s), 1e-14 * sigma * sigma);
}

TEST(AcrossProfile, IsOneAtTheRoofAndFallsAsAPowerOfHeight) {
  const AcrossParams p;
  const std::vector<double> profile = AcrossProfile(p, kFloors);
  ASSERT_EQ(profile.size(), static_cast<std::size_t>(kFloors));
  EXPECT_DOUBLE_EQ(profile.front(), std::pow(1.0 / 76.0, 0.3));  // z_1 = h = H/76
  EXPECT_EQ(profile.back(), 1.0);
  EXPECT_DOUBLE_EQ(profile[37], std::pow(38.0 / 76.0, 0.3));
  AcrossParams uniform;
  uniform.profile_exponent = 0.0;
  for (double v : AcrossProfile(uniform, 5)) EXPECT_EQ(v, 1.0);
}

TEST(GenerateAcrossLoad, IsOneProfiledHistoryOverOneFullPeriod) {
  const WindLoad& load = DefaultLoad();
  EXPECT_EQ(load.columns(), 1);
  EXPECT_EQ(load.rows(), 2 * 327680);
  EXPECT_TRUE(load.periodic());
  EXPECT_EQ(load.dt_s(), kDt);
  EXPECT_EQ(load.profile(), AcrossProfile(AcrossParams{}, kFloors));
  for (std::int64_t k = 0; k < load.rows(); k += 9973) {
    const double g = load.Row(k)[0];
    ASSERT_EQ(load.At(k, kFloors - 1), g);
    ASSERT_EQ(load.At(k, 0), load.profile()[0] * g);
    ASSERT_EQ(load.Row(k + 327680)[0], -g);  // anti-periodic over T0
  }
}

TEST(GenerateAcrossLoad, HistoryVarianceOverAWholePeriodIsTheForceVariance) {
  const WindLoad& load = DefaultLoad();
  const double sigma = AcrossForceRms(AcrossParams{}, kFloors);
  double sum = 0.0;
  double square_sum = 0.0;
  for (std::int64_t k = 0; k < load.rows(); ++k) {
    sum += load.Row(k)[0];
    square_sum += load.Row(k)[0] * load.Row(k)[0];
  }
  const auto n = static_cast<double>(load.rows());
  EXPECT_NEAR(sum / n, 0.0, kSumRelTol * sigma);
  EXPECT_NEAR(square_sum / n - (sum / n) * (sum / n), sigma * sigma, kSumRelTol * sigma * sigma);
}

TEST(GenerateAcrossLoad, EnergyIsConcentratedAroundTheSheddingFrequency) {
  const WindLoad& load = DefaultLoad();
  const AcrossParams p;
  const std::size_t size = static_cast<std::size_t>(load.rows());
  std::vector<std::complex<double>> x(size), spectrum(size);
  for (std::size_t i = 0; i < size; ++i) x[i] = load.Row(static_cast<std::int64_t>(i))[0];
  Eigen::FFT<double> fft;
  fft.fwd(spectrum.data(), x.data(), static_cast<Eigen::Index>(size));
  // Over the whole period 2 T0 line j sits at f_j = j / (2 T0) and holds 2|X_j|²/size² of the
  // mean square (j < size/2; the lines of the synthesis are the odd j).
  const double period_s = static_cast<double>(size) * kDt;
  const double f_s = SheddingFrequencyHz(p);
  double inside = 0.0, outside = 0.0, peak = 0.0, peak_hz = 0.0;
  for (std::size_t j = 1; j < size / 2; ++j) {
    const double energy = 2.0 * std::norm(spectrum[j]) / (static_cast<double>(size) * size);
    const double f = static_cast<double>(j) / period_s;
    (f >= 0.8 * f_s && f <= 1.2 * f_s ? inside : outside) += energy;
    if (energy > peak) {
      peak = energy;
      peak_hz = f;
    }
  }
  const double sigma = AcrossForceRms(p, kFloors);
  EXPECT_NEAR(inside + outside, sigma * sigma, 1e-9 * sigma * sigma);
  EXPECT_GT(inside, outside);
  // ±0.2 f_s is ±(0.2/B) in the Gaussian's variable: erf(2/3) = 0.654 of the energy, to within
  // the lines at the window's edges (each ~4 % of it).
  EXPECT_NEAR(inside / (inside + outside), std::erf(0.2 / p.bandwidth), 0.05);
  EXPECT_NEAR(peak_hz, f_s, 1.0 / AcrossSpectralDefaults().period_s);
}

TEST(GenerateAcrossLoad, SameSeedGivesSameBitsDifferentSeedDiffers) {
  const SpectralParams s = AcrossSpectralDefaults();  // dt = 5 ms: M = 65 536, quicker
  const WindLoad a = GenerateAcrossLoad(AcrossParams{}, s, 0.005, 9, 10);
  const WindLoad b = GenerateAcrossLoad(AcrossParams{}, s, 0.005, 9, 10);
  const WindLoad c = GenerateAcrossLoad(AcrossParams{}, s, 0.005, 10, 10);
  const std::size_t bytes = static_cast<std::size_t>(a.rows()) * sizeof(double);
  EXPECT_EQ(std::memcmp(a.Row(0), b.Row(0), bytes), 0);
  EXPECT_NE(std::memcmp(a.Row(0), c.Row(0), bytes), 0);
}

TEST(GenerateAcrossLoad, NamesTheKeyOfABadParameter) {
  const SpectralParams s = AcrossSpectralDefaults();
  AcrossParams p;
  p.width_m = 0.0;
  EXPECT_EQ(MessageOf(p, s), "wind.width_m = 0: must be finite and > 0");
  p = AcrossParams{};
  p.strouhal = -0.1;
  EXPECT_EQ(MessageOf(p, s), "wind.strouhal = -0.1: must be finite and > 0");
  p = AcrossParams{};
  p.profile_exponent = -1.0;
  EXPECT_EQ(MessageOf(p, s), "wind.profile_exponent = -1: must be finite and >= 0");
}

TEST(GenerateAcrossLoad, RefusesABandThatMissesTheSheddingPeak) {
  SpectralParams s = AcrossSpectralDefaults();
  s.n_frequencies = 50;  // 50 / 327.68 s = 0.153 Hz < f_s (1 + 3B) = 0.181 Hz
  EXPECT_EQ(MessageOf(AcrossParams{}, s),
            "wind.n_frequencies = 50: the simulated band wind.n_frequencies / wind.period_s = "
            "0.1525878906 Hz (wind.period_s = 327.68 s) must reach f_s (1 + 3 wind.bandwidth) = "
            "0.180952381 Hz (f_s = wind.strouhal * wind.mean_speed_mps / wind.width_m = "
            "0.09523809524 Hz): raise wind.n_frequencies to at least 60 or shorten "
            "wind.period_s to at most 276.3157895 s (keeping wind.period_s / sim.dt_s >= 2 "
            "wind.n_frequencies)");
  s.n_frequencies = 60;
  EXPECT_EQ(MessageOf(AcrossParams{}, s), "");
}

TEST(GenerateAcrossLoad, RefusesAFrequencyStepCoarserThanHalfTheBandwidth) {
  SpectralParams s = AcrossSpectralDefaults();
  s.period_s = 65.536;  // Δf = 0.0153 Hz > B f_s / 2 = 0.0143 Hz
  EXPECT_EQ(MessageOf(AcrossParams{}, s),
            "wind.period_s = 65.536: the frequency step 1 / wind.period_s = 0.01525878906 Hz "
            "must be at most wind.bandwidth * f_s / 2 = 0.01428571429 Hz to resolve the "
            "shedding peak (f_s = wind.strouhal * wind.mean_speed_mps / wind.width_m = "
            "0.09523809524 Hz): lengthen wind.period_s to at least 70 s");
}

TEST(GenerateAcrossLoad, KeepsTheSynthesisConstraintMAtLeastTwoN) {
  // T0 / dt = 327.68 / 0.32 = 1024 < 2 N: the band would pass the Nyquist frequency.
  EXPECT_EQ(MessageOf(AcrossParams{}, AcrossSpectralDefaults(), 0.32),
            "wind.period_s = 327.68: M = wind.period_s / sim.dt_s = 1024 < "
            "2·wind.n_frequencies = 2048: increase wind.period_s or reduce wind.n_frequencies");
}

}  // namespace
}  // namespace amdtdc::wind
