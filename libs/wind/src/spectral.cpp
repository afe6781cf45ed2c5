#include "amdtdc/wind/spectral.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/FFT>

#include "amdtdc/common/error.hpp"
#include "checks.hpp"

namespace amdtdc::wind {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

void CheckSpectral(const SpectralParams& p) {
  internal::RequireAtLeastOne("wind.n_frequencies", p.n_frequencies);
  internal::RequirePositive("wind.period_s", p.period_s);
}

void CheckSizes(const SpectralParams& p, const std::vector<double>& amplitudes,
                const std::vector<double>& phases) {
  const auto n = static_cast<std::size_t>(p.n_frequencies);
  if (amplitudes.size() != n || phases.size() != n) {
    throw std::invalid_argument("wind synthesis: " + std::to_string(amplitudes.size()) +
                                " amplitudes and " + std::to_string(phases.size()) +
                                " phases for wind.n_frequencies = " + std::to_string(n));
  }
}

// M = T0/dt as an integer. The FFT identity ω_k t_p = 2π (k + ½) p / M holds only for a whole
// M; the tolerance is relative so that it absorbs the rounding of the quotient alone.
std::int64_t SamplesPerPeriod(const SpectralParams& p, double dt_s) {
  CheckSpectral(p);
  internal::RequirePositive("sim.dt_s", dt_s);
  const double ratio = p.period_s / dt_s;
  const double whole = std::round(ratio);
  if (!(whole >= 1.0) || std::abs(ratio - whole) > 1e-9 * whole) {
    throw InputError("wind.period_s = " + internal::Shortest(p.period_s) +
                     ": wind.period_s / sim.dt_s = " + internal::Sig(ratio) +
                     " must be an integer (choose a period that is a whole number of control "
                     "periods)");
  }
  const auto m = static_cast<std::int64_t>(whole);
  const std::int64_t two_n = 2 * static_cast<std::int64_t>(p.n_frequencies);
  if (m < two_n) {
    throw InputError("wind.period_s = " + internal::Shortest(p.period_s) +
                     ": M = wind.period_s / sim.dt_s = " + std::to_string(m) +
                     " < 2·wind.n_frequencies = " + std::to_string(two_n) +
                     ": increase wind.period_s or reduce wind.n_frequencies");
  }
  return m;
}

std::int64_t LargestPrimeFactor(std::int64_t n) {
  std::int64_t largest = 1;
  for (std::int64_t f = 2; f * f <= n; ++f) {
    while (n % f == 0) {
      largest = f;
      n /= f;
    }
  }
  return n > 1 ? n : largest;
}

// e^{iπ n²/M} with n² reduced mod 2M in integers, so the angle stays in [0, 2π) exactly.
std::complex<double> Chirp(std::int64_t n, std::int64_t m) {
  const std::int64_t r = (n * n) % (2 * m);
  return std::polar(1.0, std::numbers::pi * static_cast<double>(r) / static_cast<double>(m));
}

// Bluestein: kp = (k² + p² − (p−k)²)/2 turns the M-point sum into a linear convolution with a
// chirp, done by power-of-two FFTs of length L ≥ M + N − 1. kissfft's generic butterfly is
// O(M p) for a prime factor p, so a period whose M has a large prime factor comes here.
std::vector<std::complex<double>> InverseDftBluestein(
    const std::vector<std::complex<double>>& coefficients, std::int64_t m) {
  const auto n = static_cast<std::int64_t>(coefficients.size());
  std::int64_t length = 1;
  while (length < m + n - 1) length *= 2;
  const auto l = static_cast<std::size_t>(length);
  std::vector<std::complex<double>> a(l, {0.0, 0.0}), c(l, {0.0, 0.0});
  for (std::int64_t k = 0; k < n; ++k) {
    a[static_cast<std::size_t>(k)] = coefficients[static_cast<std::size_t>(k)] * Chirp(k, m);
  }
  for (std::int64_t j = -(n - 1); j < m; ++j) {
    c[static_cast<std::size_t>((j + length) % length)] = std::conj(Chirp(j, m));
  }
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> fa(l), fc(l), y(l);
  fft.fwd(fa.data(), a.data(), static_cast<Eigen::Index>(length));
  fft.fwd(fc.data(), c.data(), static_cast<Eigen::Index>(length));
  for (std::size_t i = 0; i < l; ++i) fa[i] *= fc[i];
  fft.inv(y.data(), fa.data(), static_cast<Eigen::Index>(length));  // scaled by 1/L
  std::vector<std::complex<double>> sums(static_cast<std::size_t>(m));
  for (std::int64_t p = 0; p < m; ++p) {
    sums[static_cast<std::size_t>(p)] = Chirp(p, m) * y[static_cast<std::size_t>(p)];
  }
  return sums;
}

// sums[p] = Σ_{k<N} c_k e^{i2πkp/M}, p = 0..M−1.
std::vector<std::complex<double>> InverseDft(const std::vector<std::complex<double>>& coefficients,
                                             std::int64_t m) {
  constexpr std::int64_t kLargestFastFactor = 64;
  if (LargestPrimeFactor(m) > kLargestFastFactor) return InverseDftBluestein(coefficients, m);
  std::vector<std::complex<double>> spectrum(static_cast<std::size_t>(m), {0.0, 0.0});
  std::copy(coefficients.begin(), coefficients.end(), spectrum.begin());
  std::vector<std::complex<double>> sums(spectrum.size());
  Eigen::FFT<double> fft;
  fft.SetFlag(Eigen::FFT<double>::Unscaled);
  fft.inv(sums.data(), spectrum.data(), static_cast<Eigen::Index>(m));
  return sums;
}

}  // namespace

double SpectralParams::d_omega() const { return kTwoPi / period_s; }

std::vector<double> RandomPhases(int n_frequencies, std::uint64_t seed) {
  if (n_frequencies < 0) {
    throw InputError("wind.n_frequencies = " + std::to_string(n_frequencies) + ": must be >= 0");
  }
  // The raw 64-bit stream of mt19937_64 is fixed by the standard; the distributions of
  // <random> are not, so the mapping to [0, 2π) is done here: the top 53 bits as a fraction.
  std::mt19937_64 generator(seed);
  std::vector<double> phases(static_cast<std::size_t>(n_frequencies));
  for (double& phi : phases) {
    const std::uint64_t raw = generator();
    phi = static_cast<double>(raw >> 11) * 0x1p-53 * kTwoPi;
  }
  return phases;
}

std::vector<double> Amplitudes(const SpectralParams& p, const std::function<double(double)>& psd) {
  CheckSpectral(p);
  const double d_omega = p.d_omega();
  std::vector<double> amplitudes(static_cast<std::size_t>(p.n_frequencies));
  for (int k = 0; k < p.n_frequencies; ++k) {
    const double omega = (k + 0.5) * d_omega;
    const double s = psd(omega);
    if (!(std::isfinite(s) && s >= 0.0)) {
      throw InputError("wind spectrum S(" + internal::Sig(omega) +
                       " rad/s) = " + internal::Shortest(s) + ": must be finite and >= 0");
    }
    amplitudes[static_cast<std::size_t>(k)] = std::sqrt(2.0) * std::sqrt(2.0 * s * d_omega);
  }
  return amplitudes;
}

std::vector<double> SynthesizeFft(const SpectralParams& p, const std::vector<double>& amplitudes,
                                  const std::vector<double>& phases, double dt_s) {
  const std::int64_t m = SamplesPerPeriod(p, dt_s);
  CheckSizes(p, amplitudes, phases);
  const auto size = static_cast<std::size_t>(m);
  std::vector<std::complex<double>> coefficients(amplitudes.size());
  for (std::size_t k = 0; k < amplitudes.size(); ++k) {
    coefficients[k] =
        amplitudes[k] * std::complex<double>(std::cos(phases[k]), std::sin(phases[k]));
  }
  const std::vector<std::complex<double>> sums = InverseDft(coefficients, m);
  // sums[p] = Σ_k B_k e^{i2πkp/M}; the half-bin offset of the midpoint frequencies is the
  // twiddle e^{iπp/M}, of which only the real part of the product is needed.
  std::vector<double> v(size);
  const double half_bin = std::numbers::pi / static_cast<double>(m);
  for (std::size_t i = 0; i < size; ++i) {
    const double angle = half_bin * static_cast<double>(i);
    v[i] = std::cos(angle) * sums[i].real() - std::sin(angle) * sums[i].imag();
  }
  return v;
}

std::vector<double> SynthesizeDirect(const SpectralParams& p, const std::vector<double>& amplitudes,
                                     const std::vector<double>& phases, double dt_s,
                                     std::int64_t count) {
  CheckSpectral(p);
  internal::RequirePositive("sim.dt_s", dt_s);
  CheckSizes(p, amplitudes, phases);
  if (count < 0) throw std::invalid_argument("SynthesizeDirect: count < 0");
  const double d_omega = p.d_omega();
  std::vector<double> v(static_cast<std::size_t>(count), 0.0);
  for (std::int64_t i = 0; i < count; ++i) {
    const double t = static_cast<double>(i) * dt_s;
    double sum = 0.0;
    for (std::size_t k = 0; k < amplitudes.size(); ++k) {
      const double omega = (static_cast<double>(k) + 0.5) * d_omega;
      sum += amplitudes[k] * std::cos(omega * t + phases[k]);
    }
    v[static_cast<std::size_t>(i)] = sum;
  }
  return v;
}

}  // namespace amdtdc::wind
