#pragma once

#include <cstdint>
#include <vector>

#include "amdtdc/wind/load.hpp"
#include "amdtdc/wind/spectral.hpp"

namespace amdtdc::wind {

/// Parameters of the across-wind (vortex-shedding) load of a tall tower, narrow-band in the
/// style of Vickery & Clark (1972). The defaults describe a 306 m tower of 42 m square plan:
/// St = 0.1 and B = 0.3 (square section in turbulent flow), U_H = 40 m/s (strong-wind mean at
/// the roof), C_L' = 0.25 (an rms lift coefficient of the whole, fully correlated height: with
/// the profile below the rms base moment coefficient is C_L' / (2 + α) ≈ 0.11, the order of
/// force-balance tests on square buildings), α = 0.3. Chosen values, not a measurement.
struct AcrossParams {
  double mean_speed_mps = 40.0;        ///< U_H, mean speed at the roof
  double height_m = 306.0;             ///< H, roof height; storey height h = H / floors
  double width_m = 42.0;               ///< D, width across the wind
  double strouhal = 0.1;               ///< St
  double bandwidth = 0.3;              ///< B, relative bandwidth of the shedding peak
  double lift_coefficient_rms = 0.25;  ///< C_L'
  double air_density_kg_m3 = 1.225;    ///< ρ (ISA sea level)
  double profile_exponent = 0.3;       ///< α of the height profile p_i = (z_i / H)^α
};

/// Synthesis defaults for the across-wind load: T0 = 327.68 s (Δf = 1/T0 = 3.05 mHz, ~9 bins
/// per B f_s at the default f_s) and N = 1024 (band N/T0 = 3.125 Hz); with sim.dt_s = 1 ms,
/// M = T0/dt = 327 680 ≥ 2N and the stored period 2 T0 = 655.36 s exceeds a 600 s run.
SpectralParams AcrossSpectralDefaults();

/// Shedding frequency f_s = St · U_H / D, Hz.
double SheddingFrequencyHz(const AcrossParams& p);

/// rms across-wind force on a floor of unit profile, N: σ_F = ½ ρ U_H² C_L' D h, h = H / floors.
/// Precondition: floors ≥ 1.
double AcrossForceRms(const AcrossParams& p, int floors);

/// The Vickery & Clark force spectrum, one-sided in f (N²/Hz),
///   S_F(f) = σ_F² / (√π B f_s) · exp(−((1 − f/f_s)/B)²),
/// as the two-sided PSD in ω that Amplitudes() takes, N²/(rad/s):
///   S(ω) = S_F(|ω|/2π) / (4π),   so that ∫_{−∞}^{∞} S dω = ∫_0^∞ S_F df
///        = σ_F² · ½ (1 + erf(1/B)),
/// which is σ_F² but for the Gaussian's tail below f = 0 (1.2e-6 of it for B = 0.3).
double AcrossPsd(double omega_rad_s, const AcrossParams& p, double sigma_f_n);

/// The variance the synthesis gives for AcrossPsd(·, p, sigma_f_n): Σ_k 2 S(ω_k) Δω over
/// ω_k = (k + ½) Δω, k < N (spectral.hpp), N².
double AcrossBandVariance(const AcrossParams& p, const SpectralParams& spectral, double sigma_f_n);

/// Height profile p_i = (z_i / H)^α of floors i = 1..floors (returned bottom first), z_i = i h:
/// p_i = (i / floors)^α, 1 at the roof. Precondition: floors ≥ 1.
std::vector<double> AcrossProfile(const AcrossParams& p, int floors);

/// Throws InputError naming wind.n_frequencies and wind.period_s, with the fix, when the band
/// N Δω / 2π = N / T0 does not reach f_s (1 + 3B), where the spectrum has fallen to e^−9 of
/// its peak, or when the frequency step 1/T0 exceeds B f_s / 2 (fewer than two lines per
/// half-width of the peak). Precondition: the parameters of `p` are finite and > 0.
void CheckAcrossBand(const AcrossParams& p, const SpectralParams& spectral);

/// Across-wind load at the control period, one full period of the process (2 T0): one history
/// g(t), the force on a floor of unit profile, from AcrossPsd normalised so that its variance
/// over the simulated band (AcrossBandVariance) is exactly σ_F²; phases from RandomPhases(N,
/// seed). The load carries AcrossProfile(p, floors): floor i gets p_i g(t), fully correlated
/// over height. Throws InputError naming the key of a bad parameter, the band
/// (CheckAcrossBand) or the synthesis (SynthesizeFft: T0/dt whole, M ≥ 2N).
WindLoad GenerateAcrossLoad(const AcrossParams& p, const SpectralParams& spectral, double dt_s,
                            std::uint64_t seed, int floors);

}  // namespace amdtdc::wind
