#include "amdtdc/model/building.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "amdtdc/common/error.hpp"

namespace amdtdc::model {
namespace {

constexpr double kGainRelTol = 1e-12;
constexpr double kOrthogonalityRelTol = 1e-12;
constexpr double kFrequencyRelTol = 1e-12;
constexpr double kDampingRelTol = 1e-10;

const std::vector<double> kMasses = {1.2e4, 3.0e4, 2.5e4, 1.8e4, 2.2e4};
const std::vector<double> kStiffnesses = {4.0e7, 3.5e7, 3.0e7, 2.0e7, 1.5e7};
const std::vector<double> kRatios = {0.02, 0.03, 0.04, 0.05, 0.06};

DampingSpec ModalRatios(std::vector<double> ratios) {
  DampingSpec d;
  d.kind = DampingSpec::Kind::kModalRatios;
  d.modal_ratios = std::move(ratios);
  return d;
}

DampingSpec Rayleigh(double alpha_per_s, double beta_s) {
  DampingSpec d;
  d.kind = DampingSpec::Kind::kRayleigh;
  d.rayleigh_alpha_per_s = alpha_per_s;
  d.rayleigh_beta_s = beta_s;
  return d;
}

// A symmetric positive definite mass matrix with off-diagonal coupling (e.g. a lumped model
// with rotational inertia condensed out), and a shear stiffness with an extra coupling spring.
Eigen::MatrixXd CoupledMass() {
  Eigen::MatrixXd a(4, 4);
  a << 3, 1, 0, 2,  //
      1, 4, 1, 0,   //
      0, 1, 5, 1,   //
      2, 0, 1, 6;
  return 1e3 * (a * a.transpose() + 10.0 * Eigen::MatrixXd::Identity(4, 4));
}

Eigen::MatrixXd CoupledStiffness() {
  Eigen::MatrixXd k = ShearStiffnessMatrix({4e7, 3e7, 2.5e7, 2e7});
  const double brace = 5e6;  // diagonal brace from floor 1 to floor 3
  k(0, 0) += brace;
  k(2, 2) += brace;
  k(0, 2) -= brace;
  k(2, 0) -= brace;
  return k;
}

template <typename F>
std::string MessageOf(F&& make) {
  try {
    make();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

TEST(ShearStiffnessMatrix, IsTridiagonalWithStoryStiffnessesOnBothSides) {
  const Eigen::MatrixXd k = ShearStiffnessMatrix({3.0, 2.0, 1.0});
  Eigen::MatrixXd expected(3, 3);
  expected << 5, -2, 0,  //
      -2, 3, -1,         //
      0, -1, 1;
  EXPECT_EQ(k, expected);
}

TEST(Building, TopFloorGainIsInverseTopMassForUnequalShearMasses) {
  const Building b = Building::Shear(kMasses, kStiffnesses, ModalRatios(kRatios));
  const double expected = 1.0 / kMasses.back();
  EXPECT_NEAR(b.modes().b_r, expected, kGainRelTol * expected);
}

TEST(Building, TopFloorGainIsTopDiagonalOfInverseMassForCoupledMass) {
  const Building b = Building::FromMatrices(CoupledMass(), CoupledStiffness(),
                                            ModalRatios({0.02, 0.02, 0.02, 0.02}));
  const double expected = CoupledMass().inverse()(3, 3);
  EXPECT_NEAR(b.modes().b_r, expected, kGainRelTol * expected);
}

TEST(ModalAnalysis, ShapesHaveUnitTopEntryAndAreMassOrthogonal) {
  const Eigen::MatrixXd shear_mass =
      Eigen::Map<const Eigen::VectorXd>(kMasses.data(), 5).asDiagonal();
  for (const auto& [m, k] : {std::pair{shear_mass, ShearStiffnessMatrix(kStiffnesses)},
                             std::pair{CoupledMass(), CoupledStiffness()}}) {
    const ModalProperties modes = ModalAnalysis(m, k);
    const Eigen::Index n = m.rows();
    const Eigen::MatrixXd& phi = modes.shapes;
    const Eigen::MatrixXd gram = phi.transpose() * m * phi;
    for (Eigen::Index i = 0; i < n; ++i) {
      EXPECT_EQ(phi(n - 1, i), 1.0);
      EXPECT_NEAR(gram(i, i), modes.modal_mass_kg(i), kOrthogonalityRelTol * gram(i, i));
      for (Eigen::Index j = 0; j < i; ++j) {
        EXPECT_NEAR(gram(i, j), 0.0, kOrthogonalityRelTol * std::sqrt(gram(i, i) * gram(j, j)));
      }
      if (i > 0) {
        EXPECT_LT(modes.omega_rad_s(i - 1), modes.omega_rad_s(i));
      }
      const double w2 = modes.omega_rad_s(i) * modes.omega_rad_s(i);
      const Eigen::VectorXd residual = k * phi.col(i) - w2 * m * phi.col(i);
      EXPECT_LE(residual.norm(), kFrequencyRelTol * (k * phi.col(i)).norm());
    }
  }
}

TEST(ModalAnalysis, TwoEqualFloorsHaveGoldenRatioFrequencies) {
  // m1 = m2 = m, k1 = k2 = k: ω² = (3 ∓ √5)/2 · k/m, shapes [1/φ, 1] with φ the golden ratio.
  const double m = 2e4;
  const double k = 8e6;
  const ModalProperties modes =
      ModalAnalysis(m * Eigen::MatrixXd::Identity(2, 2), ShearStiffnessMatrix({k, k}));
  const double sqrt5 = std::sqrt(5.0);
  const double w1 = std::sqrt((3.0 - sqrt5) / 2.0 * k / m);
  const double w2 = std::sqrt((3.0 + sqrt5) / 2.0 * k / m);
  EXPECT_NEAR(modes.omega_rad_s(0), w1, kFrequencyRelTol * w1);
  EXPECT_NEAR(modes.omega_rad_s(1), w2, kFrequencyRelTol * w2);
  EXPECT_NEAR(modes.frequency_hz(0), w1 / (2.0 * std::numbers::pi), kFrequencyRelTol * w1);
  EXPECT_NEAR(modes.shapes(0, 0), 1.0 / std::numbers::phi, kFrequencyRelTol);
  EXPECT_NEAR(modes.shapes(0, 1), -std::numbers::phi, kFrequencyRelTol);
}

TEST(Building, ModalDampingMatrixReproducesTheRatios) {
  const Building b = Building::Shear(kMasses, kStiffnesses, ModalRatios(kRatios));
  const ModalProperties& modes = b.modes();
  const Eigen::MatrixXd modal_c = modes.shapes.transpose() * b.damping() * modes.shapes;
  const double scale = modal_c.diagonal().cwiseAbs().maxCoeff();
  for (int i = 0; i < b.dofs(); ++i) {
    const double expected =
        2.0 * kRatios[static_cast<std::size_t>(i)] * modes.omega_rad_s(i) * modes.modal_mass_kg(i);
    EXPECT_NEAR(modal_c(i, i), expected, kDampingRelTol * expected);
    EXPECT_DOUBLE_EQ(modes.damping_ratio(i), kRatios[static_cast<std::size_t>(i)]);
    for (int j = 0; j < i; ++j) EXPECT_NEAR(modal_c(i, j), 0.0, kDampingRelTol * scale);
  }
  EXPECT_EQ(b.damping(), b.damping().transpose());
}

TEST(Building, RayleighDampingIsMassPlusStiffnessProportional) {
  const double alpha = 0.05;
  const double beta = 2e-3;
  const Building b = Building::Shear(kMasses, kStiffnesses, Rayleigh(alpha, beta));
  const Eigen::MatrixXd expected_c = alpha * b.mass() + beta * b.stiffness();
  EXPECT_EQ(b.damping(), expected_c);
  for (int j = 0; j < b.dofs(); ++j) {
    const double w = b.modes().omega_rad_s(j);
    const double expected = alpha / (2.0 * w) + beta * w / 2.0;
    EXPECT_NEAR(b.modes().damping_ratio(j), expected, kDampingRelTol * expected);
    // Independently: the modal damping coefficient is 2 ξ ω m̄.
    const Eigen::VectorXd phi = b.modes().shapes.col(j);
    const double c_modal = phi.dot(b.damping() * phi);
    EXPECT_NEAR(c_modal, 2.0 * expected * w * b.modes().modal_mass_kg(j), kDampingRelTol * c_modal);
  }
}

TEST(BuildingErrors, NameTheFloorMass) {
  EXPECT_EQ(MessageOf([] {
              Building::Shear({2e4, 2e4, -3, 2e4, 2e4}, kStiffnesses, ModalRatios(kRatios));
            }),
            "building.floor_mass_kg[2] = -3: must be > 0");
  EXPECT_EQ(MessageOf([] {
              Building::Shear({INFINITY, 2e4, 2e4, 2e4, 2e4}, kStiffnesses, ModalRatios(kRatios));
            }),
            "building.floor_mass_kg[0] = inf: must be finite and > 0");
  EXPECT_EQ(MessageOf([] { Building::Shear({}, {}, ModalRatios({})); }),
            "building.floor_mass_kg is empty: expected one mass per floor");
}

TEST(BuildingErrors, NameTheStoryStiffness) {
  EXPECT_EQ(MessageOf([] {
              Building::Shear(kMasses, {4e7, 3e7, 2e7, 1e7}, ModalRatios(kRatios));
            }),
            "building.story_stiffness_n_per_m has 4 entries: expected 5 (one per floor)");
  EXPECT_EQ(MessageOf([] {
              Building::Shear(kMasses, {4e7, 0, 2e7, 1e7, 2e7}, ModalRatios(kRatios));
            }),
            "building.story_stiffness_n_per_m[1] = 0: must be > 0");
  EXPECT_EQ(MessageOf([] {
              Building::Shear(kMasses, {4e7, 3e7, 2e7, -2e7, 2e7}, ModalRatios(kRatios));
            }),
            "building.story_stiffness_n_per_m[3] = -2e+07: must be > 0");
}

TEST(BuildingErrors, NameTheDampingRatios) {
  EXPECT_EQ(MessageOf([] {
              Building::Shear(kMasses, kStiffnesses, ModalRatios({1.5, 0.02, 0.02, 0.02, 0.02}));
            }),
            "building.damping_ratios[0] = 1.5: must be in (0, 1)");
  EXPECT_EQ(MessageOf([] {
              Building::Shear(kMasses, kStiffnesses, ModalRatios({0.02, 0.02, 0, 0.02, 0.02}));
            }),
            "building.damping_ratios[2] = 0: must be in (0, 1)");
  EXPECT_EQ(MessageOf([] {
              Building::Shear(kMasses, kStiffnesses, ModalRatios({0.02, 0.02, 0.02}));
            }),
            "building.damping_ratios has 3 entries: expected 5 (one per mode)");
}

TEST(BuildingErrors, NameTheRayleighCoefficients) {
  EXPECT_EQ(MessageOf([] { Building::Shear(kMasses, kStiffnesses, Rayleigh(-1, 1e-3)); }),
            "building.rayleigh_alpha_per_s = -1: must be finite and >= 0");
  EXPECT_EQ(MessageOf([] { Building::Shear(kMasses, kStiffnesses, Rayleigh(0.1, NAN)); }),
            "building.rayleigh_beta_s = nan: must be finite and >= 0");
  EXPECT_EQ(MessageOf([] { Building::Shear({1}, {1}, Rayleigh(0, 0)); }),
            "building.rayleigh_alpha_per_s = 0, building.rayleigh_beta_s = 0 give mode 1 the "
            "damping ratio 0: must be in (0, 1)");
  // k/m = 4: ω = 2, ξ = α/(2ω) + βω/2 = 1.5/4 + 1 = 1.375.
  EXPECT_EQ(MessageOf([] { Building::Shear({1}, {4}, Rayleigh(1.5, 1)); }),
            "building.rayleigh_alpha_per_s = 1.5, building.rayleigh_beta_s = 1 give mode 1 the "
            "damping ratio 1.375: must be in (0, 1)");
}

TEST(BuildingErrors, NameTheMatrices) {
  const DampingSpec d = ModalRatios({0.02, 0.02});
  const Eigen::MatrixXd k = ShearStiffnessMatrix({2.0, 1.0});
  Eigen::MatrixXd asymmetric(2, 2);
  asymmetric << 1, 0.5,  //
      0.4, 1;
  EXPECT_EQ(MessageOf([&] { Building::FromMatrices(asymmetric, k, d); }),
            "building.mass_matrix: not symmetric: entry (0, 1) = 0.5 but (1, 0) = 0.4; expected "
            "equal entries");
  Eigen::MatrixXd indefinite(2, 2);
  indefinite << 1, 0,  //
      0, -2;
  EXPECT_EQ(
      MessageOf([&] { Building::FromMatrices(Eigen::MatrixXd::Identity(2, 2), indefinite, d); }),
      "building.stiffness_matrix: not positive definite (eigenvalues from -2 to 1); every "
      "floor must be tied to the ground through the structure");
  Eigen::MatrixXd singular_mass(2, 2);
  singular_mass << 1, 0,  //
      0, 0;
  EXPECT_EQ(MessageOf([&] { Building::FromMatrices(singular_mass, k, d); }),
            "building.mass_matrix: not positive definite (eigenvalues from 0 to 1); every degree "
            "of freedom needs a positive mass");
  Eigen::MatrixXd with_nan = Eigen::MatrixXd::Identity(2, 2);
  with_nan(1, 0) = NAN;
  EXPECT_EQ(MessageOf([&] { Building::FromMatrices(with_nan, k, d); }),
            "building.mass_matrix(1, 0) = nan: must be finite");
  EXPECT_EQ(MessageOf([&] { Building::FromMatrices(Eigen::MatrixXd::Identity(2, 3), k, d); }),
            "building.mass_matrix is 2x3: expected a square matrix");
  EXPECT_EQ(
      MessageOf([&] {
        Building::FromMatrices(Eigen::MatrixXd::Identity(2, 2), ShearStiffnessMatrix({1, 1, 1}), d);
      }),
      "building.stiffness_matrix is 3x3: expected 2x2 (the size of building.mass_matrix)");
  EXPECT_EQ(MessageOf([&] { Building::FromMatrices(Eigen::MatrixXd(), k, d); }),
            "building.mass_matrix is empty: expected an n x n matrix");
}

TEST(Building, AModeThatDoesNotMoveTheTopFloorIsAcceptedMassNormalised) {
  // Two uncoupled DOFs: the first mode is the bottom DOF alone. A mode the damper cannot
  // reach is physics, not an error: it keeps its mass-normalised shape and adds nothing to
  // the top-floor gain.
  Eigen::MatrixXd k(2, 2);
  k << 1, 0,  //
      0, 4;
  Eigen::MatrixXd m(2, 2);
  m << 2, 0,  //
      0, 3;
  const Building b = Building::FromMatrices(m, k, ModalRatios({0.1, 0.1}));
  EXPECT_FALSE(b.modes().top_normalised(0));
  EXPECT_TRUE(b.modes().top_normalised(1));
  EXPECT_NEAR(b.modes().modal_mass_kg(0), 1.0, 1e-12);
  EXPECT_NEAR(b.modes().b_r, 1.0 / 3.0, kGainRelTol / 3.0);
}

}  // namespace
}  // namespace amdtdc::model

namespace amdtdc::model {
namespace {

/// A shear tower of n storeys, 20 t floors, story stiffness falling linearly from 40 MN/m at
/// the ground to 20 MN/m at the top: a common grading.
Building GradedTower(int n) {
  std::vector<double> m(static_cast<std::size_t>(n), 20e3), k(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    k[static_cast<std::size_t>(i)] = 40e6 - 20e6 * i / std::max(1, n - 1);
  }
  DampingSpec d;
  d.modal_ratios.assign(static_cast<std::size_t>(n), 0.01);
  return Building::Shear(m, k, d);
}

TEST(TallBuildings, GradedShearTowersAreAcceptedWithTheTopGainExact) {
  for (const int n : {20, 40, 80, 150}) {
    const Building b = GradedTower(n);
    // (M⁻¹)_nn = 1 / m_n for a diagonal mass matrix.
    EXPECT_NEAR(b.modes().b_r, 1.0 / 20e3, 1e-12 / 20e3) << n << " storeys";
    // The damping matrix still gives every mode its ratio, whatever its normalisation.
    const Eigen::MatrixXd& phi = b.modes().shapes;
    const Eigen::MatrixXd modal_c = phi.transpose() * b.damping() * phi;
    for (int j = 0; j < n; ++j) {
      const double w = b.modes().omega_rad_s(j);
      const double expected = 2.0 * 0.01 * w * b.modes().modal_mass_kg(j);
      EXPECT_NEAR(modal_c(j, j), expected, 1e-8 * expected) << n << " storeys, mode " << j + 1;
    }
  }
}

TEST(TallBuildings, TheHighModesOfAGradedTowerHardlyMoveTheTop) {
  // Why the towers were refused before: their highest modes localise low in the building.
  const Building b = GradedTower(80);
  EXPECT_TRUE(b.modes().top_normalised(0));
  EXPECT_FALSE(b.modes().top_normalised.all());
}

TEST(TallBuildings, AUniformChainMatchesTheClosedFormFrequencies) {
  // n equal masses m and springs k, fixed at the ground, free at the top:
  // ω_j = 2 √(k/m) sin((2j − 1) π / (2 (2n + 1))).
  const double m = 20e3, k = 30e6;
  for (const int n : {5, 20, 40, 76, 150}) {
    DampingSpec d;
    d.modal_ratios.assign(static_cast<std::size_t>(n), 0.01);
    const Building b = Building::Shear(std::vector<double>(static_cast<std::size_t>(n), m),
                                       std::vector<double>(static_cast<std::size_t>(n), k), d);
    for (int j = 1; j <= 5; ++j) {
      const double w = 2.0 * std::sqrt(k / m) *
                       std::sin((2.0 * j - 1.0) * std::numbers::pi / (2.0 * (2.0 * n + 1.0)));
      EXPECT_NEAR(b.modes().omega_rad_s(j - 1), w, 1e-9 * w) << n << " storeys, mode " << j;
    }
  }
}

}  // namespace
}  // namespace amdtdc::model
