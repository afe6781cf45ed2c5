#pragma once

#include <Eigen/Dense>
#include <filesystem>
#include <string>
#include <vector>

namespace amdtdc::model {

/// A tall tower to generate, one lateral degree of freedom per floor. The defaults are a tower
/// in the spirit of the ASCE wind-excited 76-storey benchmark (Yang, Agrawal, Samali & Wu,
/// J. Eng. Mech. 130(4), 2004): 306 m, 76 floors, 153,000 t, first frequencies 0.16, 0.765,
/// 1.992, 3.79, 6.395 Hz. Except for 306 m and 76 storeys these are second-hand figures
/// [unverified] (docs/model.md, "The 76-storey tower preset"); this is not the benchmark model.
struct TowerSpec {
  int floors = 76;                ///< n ≥ 2, equal storey heights height_m / n
  double height_m = 306.0;        ///< H > 0, ground to roof
  double total_mass_kg = 1.53e8;  ///< > 0, split equally over the n floors (none at the ground)
  /// Natural frequencies to reproduce exactly, lowest mode first, strictly increasing, > 0;
  /// at least 2 (the first and the last fix the section) and at most n.
  std::vector<double> target_frequencies_hz = {0.16, 0.765, 1.992, 3.79, 6.395};
};

/// How TowerSpec's fields are named in error messages. The command line passes its flags
/// (`--floors`, ...), so that a message names what the user typed.
struct TowerFieldNames {
  std::string floors = "floors";
  std::string height_m = "height_m";
  std::string total_mass_kg = "total_mass_kg";
  std::string target_frequencies_hz = "target_frequencies_hz";
};

/// Largest TowerSpec::floors accepted: the fit solves the dense n×n eigenproblem ~55 times.
inline constexpr int kMaxTowerFloors = 500;

/// A generated tower: M ẍ + K x = F, floor 1 (just above the ground) first, roof last.
struct Tower {
  Eigen::MatrixXd mass_kg;              ///< n×n, diagonal, every floor total_mass_kg / n
  Eigen::MatrixXd stiffness_n_per_m;    ///< n×n, full, symmetric positive definite: K' below
  double bending_stiffness_n_m2 = 0.0;  ///< fitted EI of the uniform section, 8 digits
  double shear_stiffness_n = 0.0;       ///< fitted GA (effective shear rigidity κGA), 8 digits
  /// All n frequencies of the fitted uniform beam (M, K), ascending, before the update; the
  /// first and the m-th are the first and the last target to ~1e-8 (m = len(targets)).
  Eigen::VectorXd beam_frequency_hz;
  /// All n frequencies of (M, K'), ascending: the first len(targets) are the targets, the
  /// others are the beam's.
  Eigen::VectorXd frequency_hz;
};

/// Throws InputError naming the field (with `names`), the value and what is expected when:
/// floors < 2 or > kMaxTowerFloors; height_m or total_mass_kg not finite and > 0; fewer than 2
/// or more than `floors` targets; a target not finite and > 0, or not above the one before.
void ValidateTowerSpec(const TowerSpec& spec, const TowerFieldNames& names = {});

/// Lateral stiffness of a uniform cantilever of `floors` equal storeys (height h = height_m /
/// floors) on a fixed base, each storey a Timoshenko beam element (bending EI, shear GA; the
/// element is exact for a uniform member under end loads). On [u_a, θ_a, u_b, θ_b], with
/// φ = 12 EI / (GA h²):
///
///     k_e = EI / ((1 + φ) h³) · [ 12    6h        −12   6h
///                                 6h    (4+φ)h²   −6h   (2−φ)h²
///                                 −12   −6h       12    −6h
///                                 6h    (2−φ)h²   −6h   (4+φ)h² ]
///
/// Every floor has a lateral displacement u_i and a rotation θ_i; the ground has neither. No
/// mass or load acts on the rotations, so they are condensed out statically:
/// K = K_uu − K_uθ K_θθ⁻¹ K_θu, n×n, full, symmetric positive definite, in N/m. Its inverse's
/// roof entry is the cantilever's tip compliance H³/(3EI) + H/GA. GA → ∞ gives an
/// Euler–Bernoulli cantilever (frequency ratios 1 : 6.27 : 17.5), EI → ∞ a shear chain of
/// storey stiffness GA/h (1 : 3 : 5). Throws InputError naming `floors`, `height_m`,
/// `bending_stiffness_n_m2` or `shear_stiffness_n` when one is not finite and > 0 (floors ≥ 1).
Eigen::MatrixXd CantileverStiffnessMatrix(int floors, double height_m,
                                          double bending_stiffness_n_m2, double shear_stiffness_n);

/// The spectral update that sets the lowest m = len(targets) natural frequencies of (M, K)
/// exactly and keeps every mode shape: with the mass-normalised shapes Φ_m of the m lowest
/// modes (Φ_mᵀ M Φ_m = I) and their eigenvalues Λ_m = diag(ω_j²),
///
///     K' = K + M Φ_m (Λ_target − Λ_m) Φ_mᵀ M,
///
/// so that K' φ_j = ω_target,j² M φ_j for j ≤ m and K' φ_j = K φ_j for j > m. K' is
/// symmetric positive definite when K is and the targets are > 0. The modes keep their order
/// only if the last target is below the frequency of mode m+1 of (M, K).
/// Preconditions: M and K n×n symmetric positive definite. Throws InputError naming `field`
/// (e.g. `target_frequencies_hz[4] = 6.395: must be below ...`) for targets that are not
/// finite and > 0, not increasing, more than n, or that would reorder the modes; checks that
/// K' is positive definite and reproduces the targets to 1e-9 relative.
Eigen::MatrixXd UpdateLowestFrequencies(const Eigen::MatrixXd& mass_kg,
                                        const Eigen::MatrixXd& stiffness_n_per_m,
                                        const std::vector<double>& target_frequencies_hz,
                                        const std::string& field = "target_frequencies_hz");

/// Generates the tower of `spec`:
///  1. M = (total_mass_kg / n) I.
///  2. EI and GA of a uniform section (CantileverStiffnessMatrix) such that the beam's lowest
///     frequency is the first target and its frequency m (m = len(targets)) the last target:
///     f_m/f₁ depends only on GA H²/EI and is found by bisection in its logarithm; EI then
///     scales f₁. f_m/f₁ must lie between the shear-chain and the bending limits of an
///     n-floor cantilever (2m−1 and, for m = 2 … 5, about 6.27, 17.6, 34.4, 56.9). EI and
///     GA are then rounded to 8 significant digits, so that last-bit differences of the
///     eigen-solver between machines do not reach the result (f₁ and f_m of the rounded
///     beam are off by ~1e-8; step 3 sets them exactly).
///     Why the first and the last target, not the first two: a uniform beam with the
///     benchmark's f₂/f₁ = 4.78 has its frequencies 5 and 6 at about 3.6 and 4.5 Hz, below
///     the fourth and fifth targets (3.79, 6.395 Hz), so step 3 would reorder the modes.
///     Matching f_m instead keeps every target below the beam's frequency m+1 (the beam's
///     f_{m+1} > f_m = last target); for m = 2 it is the fit to the first two.
///  3. K' = UpdateLowestFrequencies(M, K, targets): the first m frequencies become the
///     targets, the mode shapes and the frequencies above m stay the beam's.
/// Throws InputError: ValidateTowerSpec; a ratio f_m/f₁ outside the limits, naming the last
/// target.
Tower BuildTower(const TowerSpec& spec, const TowerFieldNames& names = {});

/// Writes a matrix as CSV without a header, one row per line, entries separated by commas,
/// each with 17 significant digits (reads back as the same double). Writes `path.tmp` and
/// renames it to `path`. Throws std::invalid_argument on a non-finite entry (naming its row
/// and column, nothing written), std::runtime_error if the file cannot be written.
void WriteMatrixCsv(const std::filesystem::path& path, const Eigen::MatrixXd& matrix);

}  // namespace amdtdc::model
