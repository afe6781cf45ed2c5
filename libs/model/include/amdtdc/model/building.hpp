#pragma once

#include <Eigen/Dense>
#include <vector>

namespace amdtdc::model {

/// How the building's damping matrix is formed. Both forms are classical (the damping matrix
/// is diagonalised by the undamped mode shapes).
struct DampingSpec {
  enum class Kind { kModalRatios, kRayleigh };
  Kind kind = Kind::kModalRatios;
  /// Modal damping ratios ξ_j, one per mode, lowest mode first, each in (0, 1).
  std::vector<double> modal_ratios;
  /// Rayleigh damping C = α M + β K: α in 1/s, β in s (ξ_j = α/(2ω_j) + βω_j/2).
  double rayleigh_alpha_per_s = 0.0;
  double rayleigh_beta_s = 0.0;
};

/// Modal properties of the undamped building, modes sorted by increasing frequency.
/// Mode shapes are normalised so that the top-floor entry φ_j(n) = 1 (paper Eq. 2) where that
/// is defined; a mode that hardly moves the top floor (|φ_j(n)| ≤ 1e-10 max|φ_j|, a high mode
/// localised low in a graded tower) keeps its mass-normalised shape (φ_jᵀ M φ_j = 1). Nothing
/// computed from them depends on the scaling.
struct ModalProperties {
  Eigen::VectorXd omega_rad_s;     ///< natural circular frequencies ω_j
  Eigen::VectorXd frequency_hz;    ///< ω_j / 2π
  Eigen::VectorXd damping_ratio;   ///< ξ_j
  Eigen::MatrixXd shapes;          ///< Φ, column j is φ_j (see top_normalised)
  Eigen::VectorXd modal_mass_kg;   ///< m̄_j = φ_jᵀ M φ_j
  /// Whether φ_j(n) = 1 (the paper's normalisation, defined), else φ_jᵀ M φ_j = 1.
  Eigen::Array<bool, Eigen::Dynamic, 1> top_normalised;
  /// b_r = Σ_j φ_j(n)² / m̄_j (Eq. 10, Σ_j 1/m̄_j when every φ_j(n) = 1), the true input gain
  /// of the top-floor acceleration (1/kg). Equals (M⁻¹)_nn.
  double b_r = 0.0;
};

/// A linear building model M ẍ + C ẋ + K x = e_n f + F_e (paper Eq. 1), n degrees of freedom,
/// one per floor, bottom floor first; the control force acts on the top floor (DOF n).
/// Immutable after construction.
class Building {
 public:
  /// Shear building: floor masses m_i (kg) and story stiffnesses k_i (N/m), bottom story first
  /// (k_1 connects floor 1 to the ground). Throws InputError naming the field, e.g.
  /// `building.floor_mass_kg[2] = -3: must be > 0`, on non-positive or non-finite values, on
  /// lists of different lengths, on damping ratios outside (0, 1) or of the wrong count.
  static Building Shear(const std::vector<double>& floor_mass_kg,
                        const std::vector<double>& story_stiffness_n_per_m,
                        const DampingSpec& damping);

  /// General building from mass and stiffness matrices (n×n, symmetric, positive definite).
  /// Throws InputError naming `building.mass_matrix` / `building.stiffness_matrix` otherwise.
  static Building FromMatrices(const Eigen::MatrixXd& mass_kg,
                               const Eigen::MatrixXd& stiffness_n_per_m,
                               const DampingSpec& damping);

  int dofs() const { return static_cast<int>(mass_.rows()); }
  const Eigen::MatrixXd& mass() const { return mass_; }
  const Eigen::MatrixXd& stiffness() const { return stiffness_; }
  const Eigen::MatrixXd& damping() const { return damping_; }
  const ModalProperties& modes() const { return modes_; }

 private:
  Building(Eigen::MatrixXd m, Eigen::MatrixXd k, const DampingSpec& damping);
  Eigen::MatrixXd mass_, stiffness_, damping_;
  ModalProperties modes_;
};

/// Tridiagonal stiffness matrix of a shear building from story stiffnesses, bottom first.
Eigen::MatrixXd ShearStiffnessMatrix(const std::vector<double>& story_stiffness_n_per_m);

/// Undamped modal analysis of K φ = ω² M φ (φ_j(n) = 1 where defined); damping_ratio left
/// zero. Any symmetric positive definite pair is accepted.
ModalProperties ModalAnalysis(const Eigen::MatrixXd& mass_kg,
                              const Eigen::MatrixXd& stiffness_n_per_m);

/// Classical damping from modal ratios: C = M Φ diag(2 ξ_j ω_j / m̄_j) Φᵀ M.
Eigen::MatrixXd ModalDampingMatrix(const Eigen::MatrixXd& mass_kg, const ModalProperties& modes,
                                   const std::vector<double>& ratios);

}  // namespace amdtdc::model
