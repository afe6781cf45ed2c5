#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace amdtdc::wind {

/// Spectral representation (Shinozuka & Deodatis 1991), the canonical amplitude form fed the
/// two-sided PSD S:
///   v(t) = √2 Σ_{k=0}^{N−1} √(2 S(ω_k) Δω) cos(ω_k t + φ_k),   ω_k = (k + ½) Δω,
/// with φ_k independent and uniform in [0, 2π). (Eq. 30 as printed, fed the two-sided S, gives
/// half the target variance.) Midpoint frequencies: no bin is dropped at ω = 0 and the band
/// [0, N Δω] is covered by the midpoint rule. The process is anti-periodic with T0 = 2π/Δω
/// (v(t + T0) = −v(t)), so periodic with 2 T0; over whole multiples of 2 T0 its sample variance
/// equals Σ_k 2 S(ω_k) Δω whatever the phases.
struct SpectralParams {
  int n_frequencies = 8192;  ///< N
  double period_s = 81.92;   ///< T0 = 2π/Δω; paper Δω = 0.0767 rad/s, N Δω = 628 rad/s (100 Hz)
  double d_omega() const;    ///< Δω = 2π / T0
};

/// Random phases φ_k, k = 0..N−1, from a seeded std::mt19937_64, each uniform in [0, 2π)
/// (computed from the generator's raw 64-bit output, so identical on every platform).
std::vector<double> RandomPhases(int n_frequencies, std::uint64_t seed);

/// Amplitudes A_k = √2 √(2 S(ω_k) Δω) at ω_k = (k + ½) Δω.
std::vector<double> Amplitudes(const SpectralParams& p, const std::function<double(double)>& psd);

/// v(t_p), t_p = p dt, p = 0..M−1 with M = T0/dt, by one M-point FFT (Eigen FFT), M ≥ 2N
/// required (no aliasing). The rest of the process follows from anti-periodicity:
/// v(t_{p+M}) = −v(t_p). Throws InputError naming `wind.period_s` / `sim.dt_s` when T0/dt is
/// not an integer (within 1e-9) or M < 2N.
std::vector<double> SynthesizeFft(const SpectralParams& p, const std::vector<double>& amplitudes,
                                  const std::vector<double>& phases, double dt_s);

/// Same as SynthesizeFft by the direct sum over k for p = 0..count−1 (reference, O(N·count)).
std::vector<double> SynthesizeDirect(const SpectralParams& p,
                                     const std::vector<double>& amplitudes,
                                     const std::vector<double>& phases, double dt_s,
                                     std::int64_t count);

}  // namespace amdtdc::wind
