#pragma once

#include <vector>

namespace amdtdc::sim {

/// One-sided power spectral density, units²/Hz, at frequencies k·fs/segment, k = 0..segment/2.
struct Spectrum {
  std::vector<double> frequency_hz;
  std::vector<double> psd;
};

/// Welch estimate: Hann-windowed segments of `segment` samples (even), 50 % overlap, mean
/// removed per segment, averaged periodograms scaled so that Σ psd·Δf = variance. If the
/// signal is shorter than a segment the segment shrinks to the largest even length that fits.
Spectrum WelchPsd(const std::vector<double>& signal, double sample_rate_hz, int segment);

}  // namespace amdtdc::sim
