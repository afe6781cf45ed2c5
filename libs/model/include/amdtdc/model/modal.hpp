#pragma once

#include <Eigen/Dense>
#include <vector>

#include "amdtdc/model/building.hpp"

namespace amdtdc::model {

/// A building in modal coordinates, x = Σ_j ψ_j η_j, each coordinate an independent
/// oscillator of unit mass (classical damping decouples them):
///   η̈_j + 2 ξ_j ω_j η̇_j + ω_j² η_j = ψ_jᵀ u,   u = e_n f + F_e.
///
/// `kept` lowest modes are kept with mass-normalised shapes (ψ_jᵀ M ψ_j = 1). When modes are
/// truncated (kept < n), one residual coordinate carries them. Its shape is along the
/// truncated modes' static deflection under a unit top-floor force,
/// v = Σ_{j>r} ψ_j ψ_j(n) / ω_j², with the stiffness of that deflection, k = v(n) =
/// Σ_{j>r} ψ_j(n)² / ω_j² (Galerkin, vᵀ K v), and the mass m = v(n)² / b_t that makes its
/// top-floor input gain b_t = Σ_{j>r} ψ_j(n)²; stored scaled to unit mass, ψ_e = v / √m,
/// ω_e² = k / m = b_t / v(n). Then
///  - the top floor's static response to any load is exact (its static flexibility row is the
///    full model's), and every floor's static response to the top-floor force is exact;
///  - the top-floor acceleration's instantaneous input gain Σ_j ψ_j(n)² is the full model's
///    b_r = (M⁻¹)_nn, so the TDC loop sees the true b (the stability bound b̂ > b/2 and the
///    time-delay estimate are those of the full building).
/// The residual's damping ratio is the truncated modes' ratios averaged with their static
/// weights ψ_j(n)² / ω_j². With kept = n there is no residual and the model is the full
/// building, exactly. A truncated part that hardly moves the top floor (b_t ≤ 1e-14 b_r, e.g.
/// only modes localised low in a graded tower) gets no residual.
struct ModalModel {
  int n = 0;               ///< floors
  int kept = 0;            ///< r: lowest modes kept
  bool residual = false;   ///< whether the last coordinate is the residual
  Eigen::VectorXd omega;   ///< ω_j, rad/s (m entries: kept modes, then the residual)
  Eigen::VectorXd xi;      ///< ξ_j
  Eigen::MatrixXd shapes;  ///< n × m: ψ_j

  int coordinates() const { return static_cast<int>(omega.size()); }  ///< m = kept + residual
  /// Σ_j ψ_j(n)²: the top-floor acceleration's instantaneous gain from the top force.
  double TopInputGain() const { return shapes.row(n - 1).squaredNorm(); }
};

/// Builds the modal model keeping the `kept` lowest modes (1 ≤ kept ≤ n). Throws InputError
/// naming `building.modes` otherwise.
ModalModel ReduceModes(const Building& building, int kept);

/// One exact zero-order-hold step of every modal coordinate over h seconds, with the
/// generalised force p_j held: [η; η̇]' = [a11 a12; a21 a22] [η; η̇] + [b1; b2] p.
struct ModalStep {
  Eigen::ArrayXd a11, a12, a21, a22, b1, b2;
};

/// Discretises each coordinate exactly (the exponential of its 3×3 augmented matrix).
/// Throws std::invalid_argument for h ≤ 0.
ModalStep DiscretizeModal(const ModalModel& model, double h_s);

/// Complex frequency response of the top-floor acceleration to the top-floor force,
/// H(ω) = Σ_j ψ_j(n)² (−ω²) / (ω_j² − ω² + 2iξ_jω_jω), at each ω (rad/s), 1/kg.
Eigen::VectorXcd TopAccelerationResponse(const ModalModel& model, const Eigen::VectorXd& omega);

}  // namespace amdtdc::model
