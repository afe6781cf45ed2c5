#include "amdtdc/sim/spectrum.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace amdtdc::sim {
namespace {

TEST(WelchPsd, IntegratesToTheVarianceOfASine) {
  // A sine of amplitude 2 at a bin frequency: variance 2, all of it near that frequency.
  const double fs = 100.0;
  std::vector<double> x(1 << 14);
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = 2.0 * std::sin(2 * std::numbers::pi * 5.0 * static_cast<double>(i) / fs);
  }
  const Spectrum s = WelchPsd(x, fs, 1024);
  double total = 0.0;
  for (double p : s.psd) total += p * (s.frequency_hz[1] - s.frequency_hz[0]);
  // Hann leakage spreads the line over three bins but keeps its power; 1 % covers the
  // partial first/last segments of the average.
  EXPECT_NEAR(total, 2.0, 0.02);
  std::size_t peak = 0;
  for (std::size_t k = 0; k < s.psd.size(); ++k) peak = s.psd[k] > s.psd[peak] ? k : peak;
  EXPECT_NEAR(s.frequency_hz[peak], 5.0, 0.1);
}

}  // namespace
}  // namespace amdtdc::sim
