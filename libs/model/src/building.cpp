#include "amdtdc/model/building.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "amdtdc/common/error.hpp"
#include "internal/format.hpp"

namespace amdtdc::model {
namespace {

using internal::FormatNumber;
using internal::Indexed;

constexpr const char* kMassField = "building.floor_mass_kg";
constexpr const char* kStiffnessField = "building.story_stiffness_n_per_m";
constexpr const char* kRatiosField = "building.damping_ratios";
constexpr const char* kAlphaField = "building.rayleigh_alpha_per_s";
constexpr const char* kBetaField = "building.rayleigh_beta_s";
constexpr const char* kMassMatrixField = "building.mass_matrix";
constexpr const char* kStiffnessMatrixField = "building.stiffness_matrix";

// Asymmetry below this fraction of the largest entry is rounding (e.g. a matrix assembled in
// a different order or read back from text), not a modelling error.
constexpr double kSymmetryRelTol = 1e-12;
// An eigenvalue this small against the largest is zero to working precision: the matrix is
// singular (a floor not tied to the ground, or a massless DOF).
constexpr double kDefinitenessRelTol = 64 * std::numeric_limits<double>::epsilon();
// A mode whose top-floor entry is this small against its largest entry hardly moves the top
// floor (a high mode of a graded tower, localised low in the building): the paper's φ(n) = 1
// normalisation is not defined for it, and it keeps its mass-normalised shape.
constexpr double kTopFloorRelTol = 1e-10;

void CheckPositiveList(const std::vector<double>& values, const char* field) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    if (!std::isfinite(v)) {
      throw InputError(Indexed(field, i) + " = " + FormatNumber(v) + ": must be finite and > 0");
    }
    if (!(v > 0.0)) throw InputError(Indexed(field, i) + " = " + FormatNumber(v) + ": must be > 0");
  }
}

std::string Entry(const char* field, Eigen::Index i, Eigen::Index j) {
  return std::string(field) + "(" + std::to_string(i) + ", " + std::to_string(j) + ")";
}

// Throws unless a is finite, symmetric to rounding and positive definite; returns the exactly
// symmetric part.
Eigen::MatrixXd CheckedSymmetricPositiveDefinite(const Eigen::MatrixXd& a, const char* field,
                                                 const char* fix) {
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      if (!std::isfinite(a(i, j))) {
        throw InputError(Entry(field, i, j) + " = " + FormatNumber(a(i, j)) + ": must be finite");
      }
    }
  }
  const double scale = a.cwiseAbs().maxCoeff();
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = i + 1; j < a.cols(); ++j) {
      if (std::abs(a(i, j) - a(j, i)) > kSymmetryRelTol * scale) {
        throw InputError(std::string(field) + ": not symmetric: entry (" + std::to_string(i) +
                         ", " + std::to_string(j) + ") = " + FormatNumber(a(i, j)) + " but (" +
                         std::to_string(j) + ", " + std::to_string(i) +
                         ") = " + FormatNumber(a(j, i)) + "; expected equal entries");
      }
    }
  }
  Eigen::MatrixXd sym = 0.5 * (a + a.transpose());
  const Eigen::VectorXd eig =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(sym, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(eig(0) > kDefinitenessRelTol * std::abs(eig(eig.size() - 1)))) {
    throw InputError(std::string(field) + ": not positive definite (eigenvalues from " +
                     FormatNumber(eig(0)) + " to " + FormatNumber(eig(eig.size() - 1)) + "); " +
                     fix);
  }
  return sym;
}

}  // namespace

Eigen::MatrixXd ShearStiffnessMatrix(const std::vector<double>& story_stiffness_n_per_m) {
  const auto n = static_cast<Eigen::Index>(story_stiffness_n_per_m.size());
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    // Story i joins floor i − 1 (the ground for i = 0) to floor i.
    const double ki = story_stiffness_n_per_m[static_cast<std::size_t>(i)];
    k(i, i) += ki;
    if (i > 0) {
      k(i - 1, i - 1) += ki;
      k(i - 1, i) -= ki;
      k(i, i - 1) -= ki;
    }
  }
  return k;
}

ModalProperties ModalAnalysis(const Eigen::MatrixXd& mass_kg,
                              const Eigen::MatrixXd& stiffness_n_per_m) {
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(
      stiffness_n_per_m, mass_kg, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
  if (solver.info() != Eigen::Success) {
    throw std::runtime_error("ModalAnalysis: generalized eigensolver did not converge");
  }
  const Eigen::Index n = mass_kg.rows();
  ModalProperties modes;
  // Eigen returns the eigenvalues ascending, so the modes are already sorted by frequency.
  modes.omega_rad_s = solver.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  modes.frequency_hz = modes.omega_rad_s / (2.0 * std::numbers::pi);
  modes.damping_ratio = Eigen::VectorXd::Zero(n);
  modes.shapes = solver.eigenvectors();  // mass-normalised: φᵀ M φ = 1
  modes.modal_mass_kg.resize(n);
  modes.top_normalised.resize(n);
  Eigen::VectorXd gain(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    auto phi = modes.shapes.col(j);
    const double top = phi(n - 1);
    // The paper's normalisation (Eq. 2) where it is defined; every quantity below is
    // independent of the scaling.
    const bool defined = std::abs(top) > kTopFloorRelTol * phi.cwiseAbs().maxCoeff();
    modes.top_normalised(j) = defined;
    if (defined) phi /= top;
    modes.modal_mass_kg(j) = phi.dot(mass_kg * phi);
    // Mode j's share of the top-floor input gain, φ_j(n)² / m̄_j (1 / m̄_j when φ_j(n) = 1).
    gain(j) = phi(n - 1) * phi(n - 1) / modes.modal_mass_kg(j);
  }
  modes.b_r = gain.sum();
  return modes;
}

Eigen::MatrixXd ModalDampingMatrix(const Eigen::MatrixXd& mass_kg, const ModalProperties& modes,
                                   const std::vector<double>& ratios) {
  const Eigen::Index n = modes.shapes.cols();
  if (static_cast<Eigen::Index>(ratios.size()) != n) {
    throw std::invalid_argument("ModalDampingMatrix: " + std::to_string(ratios.size()) +
                                " ratios for " + std::to_string(n) + " modes");
  }
  Eigen::VectorXd diag(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    diag(j) =
        2.0 * ratios[static_cast<std::size_t>(j)] * modes.omega_rad_s(j) / modes.modal_mass_kg(j);
  }
  const Eigen::MatrixXd m_phi = mass_kg * modes.shapes;
  const Eigen::MatrixXd c = m_phi * diag.asDiagonal() * m_phi.transpose();
  return 0.5 * (c + c.transpose());
}

Building Building::Shear(const std::vector<double>& floor_mass_kg,
                         const std::vector<double>& story_stiffness_n_per_m,
                         const DampingSpec& damping) {
  if (floor_mass_kg.empty()) {
    throw InputError(std::string(kMassField) + " is empty: expected one mass per floor");
  }
  CheckPositiveList(floor_mass_kg, kMassField);
  if (story_stiffness_n_per_m.size() != floor_mass_kg.size()) {
    throw InputError(std::string(kStiffnessField) + " has " +
                     std::to_string(story_stiffness_n_per_m.size()) + " entries: expected " +
                     std::to_string(floor_mass_kg.size()) + " (one per floor)");
  }
  CheckPositiveList(story_stiffness_n_per_m, kStiffnessField);
  const Eigen::VectorXd m = Eigen::Map<const Eigen::VectorXd>(
      floor_mass_kg.data(), static_cast<Eigen::Index>(floor_mass_kg.size()));
  return Building(m.asDiagonal(), ShearStiffnessMatrix(story_stiffness_n_per_m), damping);
}

Building Building::FromMatrices(const Eigen::MatrixXd& mass_kg,
                                const Eigen::MatrixXd& stiffness_n_per_m,
                                const DampingSpec& damping) {
  const auto size = [](const Eigen::MatrixXd& a) {
    return std::to_string(a.rows()) + "x" + std::to_string(a.cols());
  };
  if (mass_kg.size() == 0) {
    throw InputError(std::string(kMassMatrixField) + " is empty: expected an n x n matrix");
  }
  if (mass_kg.rows() != mass_kg.cols()) {
    throw InputError(std::string(kMassMatrixField) + " is " + size(mass_kg) +
                     ": expected a square matrix");
  }
  if (stiffness_n_per_m.rows() != mass_kg.rows() || stiffness_n_per_m.cols() != mass_kg.cols()) {
    throw InputError(std::string(kStiffnessMatrixField) + " is " + size(stiffness_n_per_m) +
                     ": expected " + size(mass_kg) + " (the size of " + kMassMatrixField + ")");
  }
  Eigen::MatrixXd m = CheckedSymmetricPositiveDefinite(
      mass_kg, kMassMatrixField, "every degree of freedom needs a positive mass");
  Eigen::MatrixXd k = CheckedSymmetricPositiveDefinite(
      stiffness_n_per_m, kStiffnessMatrixField,
      "every floor must be tied to the ground through the structure");
  return Building(std::move(m), std::move(k), damping);
}

Building::Building(Eigen::MatrixXd m, Eigen::MatrixXd k, const DampingSpec& damping)
    : mass_(std::move(m)), stiffness_(std::move(k)), modes_(ModalAnalysis(mass_, stiffness_)) {
  const Eigen::Index n = mass_.rows();
  switch (damping.kind) {
    case DampingSpec::Kind::kModalRatios: {
      const auto& ratios = damping.modal_ratios;
      if (static_cast<Eigen::Index>(ratios.size()) != n) {
        throw InputError(std::string(kRatiosField) + " has " + std::to_string(ratios.size()) +
                         " entries: expected " + std::to_string(n) + " (one per mode)");
      }
      for (std::size_t j = 0; j < ratios.size(); ++j) {
        if (!(ratios[j] > 0.0 && ratios[j] < 1.0)) {
          throw InputError(Indexed(kRatiosField, j) + " = " + FormatNumber(ratios[j]) +
                           ": must be in (0, 1)");
        }
      }
      damping_ = ModalDampingMatrix(mass_, modes_, ratios);
      modes_.damping_ratio = Eigen::Map<const Eigen::VectorXd>(ratios.data(), n);
      break;
    }
    case DampingSpec::Kind::kRayleigh: {
      const double alpha = damping.rayleigh_alpha_per_s;
      const double beta = damping.rayleigh_beta_s;
      for (const auto& [field, value] :
           {std::pair{kAlphaField, alpha}, std::pair{kBetaField, beta}}) {
        if (!(std::isfinite(value) && value >= 0.0)) {
          throw InputError(std::string(field) + " = " + FormatNumber(value) +
                           ": must be finite and >= 0");
        }
      }
      const Eigen::VectorXd& w = modes_.omega_rad_s;
      modes_.damping_ratio = alpha / 2.0 * w.cwiseInverse() + beta / 2.0 * w;
      for (Eigen::Index j = 0; j < n; ++j) {
        const double xi = modes_.damping_ratio(j);
        if (!(xi > 0.0 && xi < 1.0)) {
          throw InputError(std::string(kAlphaField) + " = " + FormatNumber(alpha) + ", " +
                           kBetaField + " = " + FormatNumber(beta) + " give mode " +
                           std::to_string(j + 1) + " the damping ratio " + FormatNumber(xi) +
                           ": must be in (0, 1)");
        }
      }
      damping_ = alpha * mass_ + beta * stiffness_;
      break;
    }
  }
}

}  // namespace amdtdc::model
