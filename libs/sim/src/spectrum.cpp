#include "amdtdc/sim/spectrum.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <unsupported/Eigen/FFT>

namespace amdtdc::sim {

Spectrum WelchPsd(const std::vector<double>& signal, double sample_rate_hz, int segment) {
  Spectrum out;
  std::size_t len = static_cast<std::size_t>(segment);
  if (signal.size() < len) len = signal.size() & ~std::size_t{1};
  if (len < 4) return out;
  std::vector<double> window(len);
  double window_power = 0.0;
  for (std::size_t i = 0; i < len; ++i) {
    window[i] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) /
                                     static_cast<double>(len));
    window_power += window[i] * window[i];
  }
  const std::size_t bins = len / 2 + 1;
  out.psd.assign(bins, 0.0);
  Eigen::FFT<double> fft;
  std::vector<double> buf(len);
  std::vector<std::complex<double>> spec;
  std::size_t segments = 0;
  for (std::size_t start = 0; start + len <= signal.size(); start += len / 2) {
    double mean = 0.0;
    for (std::size_t i = 0; i < len; ++i) mean += signal[start + i];
    mean /= static_cast<double>(len);
    for (std::size_t i = 0; i < len; ++i) buf[i] = (signal[start + i] - mean) * window[i];
    fft.fwd(spec, buf);
    for (std::size_t k = 0; k < bins; ++k) out.psd[k] += std::norm(spec[k]);
    ++segments;
  }
  const double scale = 1.0 / (sample_rate_hz * window_power * static_cast<double>(segments));
  for (std::size_t k = 0; k < bins; ++k) {
    const bool edge = k == 0 || k == bins - 1;
    out.psd[k] *= scale * (edge ? 1.0 : 2.0);
  }
  out.frequency_hz.resize(bins);
  for (std::size_t k = 0; k < bins; ++k) {
    out.frequency_hz[k] = static_cast<double>(k) * sample_rate_hz / static_cast<double>(len);
  }
  return out;
}

}  // namespace amdtdc::sim
