#pragma once

namespace amdtdc::wind {

/// Parameters of the Kaimal along-wind spectrum (paper Eq. 29). The paper does not give them;
/// the defaults describe a 5-story building of 3.5 m stories in suburban terrain: reference
/// height z = 17.5 m (the roof), mean speed V̄(z) = 20 m/s, shear velocity U* = 2 m/s
/// (log law U* = κ V̄ / ln(z/z0) with κ = 0.4, z0 ≈ 0.3 m). σ_v² = 6 U*² for Kaimal.
struct KaimalParams {
  double shear_velocity_mps = 2.0;  ///< U*
  double mean_speed_mps = 20.0;     ///< V̄(z)
  double height_m = 17.5;           ///< z
};

/// Two-sided Kaimal PSD in ω (paper Eq. 29), (m/s)²/(rad/s):
///   S(ω) = ½ · 1/(2π) · 200 U*² (z/V̄) / (1 + 50 |ω| z / (2π V̄))^{5/3}.
/// ∫_{−∞}^{∞} S dω = 6 U*².
double KaimalPsd(double omega_rad_s, const KaimalParams& p);

/// Closed form of ∫_{−ω}^{ω} S dω = 2 ∫_0^ω S dω, (m/s)², for ω ≥ 0.
double KaimalBandVariance(double omega_rad_s, const KaimalParams& p);

}  // namespace amdtdc::wind
