#include "amdtdc/model/modal.hpp"

#include <gtest/gtest.h>

#include <complex>
#include <string>
#include <vector>

#include "amdtdc/common/error.hpp"
#include "amdtdc/model/discretize.hpp"

namespace amdtdc::model {
namespace {

// A 40-storey shear tower, 20 t floors, story stiffness falling linearly 40 → 20 MN/m, 2 %.
Building GradedTower(int floors = 40) {
  std::vector<double> m(static_cast<std::size_t>(floors), 2.0e4);
  std::vector<double> k(static_cast<std::size_t>(floors));
  for (int i = 0; i < floors; ++i) k[static_cast<std::size_t>(i)] = 4.0e7 - 2.0e7 * i / (floors - 1);
  DampingSpec d;
  d.modal_ratios.assign(static_cast<std::size_t>(floors), 0.02);
  return Building::Shear(m, k, d);
}

// Static top-floor flexibility row of the modal model: Σ_j ψ_j(n) ψ_jᵀ / (m_j ω_j²).
Eigen::RowVectorXd StaticTopRow(const ModalModel& mm) {
  Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(mm.n);
  for (int j = 0; j < mm.coordinates(); ++j) {
    row += mm.shapes(mm.n - 1, j) * mm.shapes.col(j).transpose() /
           (mm.omega(j) * mm.omega(j));
  }
  return row;
}

// H(ω) of the top-floor acceleration to the top force from the matrices themselves.
std::complex<double> DirectResponse(const Building& b, double w) {
  const int n = b.dofs();
  const Eigen::MatrixXcd dyn = b.stiffness().cast<std::complex<double>>() -
                               w * w * b.mass().cast<std::complex<double>>() +
                               std::complex<double>(0.0, w) * b.damping().cast<std::complex<double>>();
  Eigen::VectorXcd e = Eigen::VectorXcd::Zero(n);
  e(n - 1) = 1.0;
  const Eigen::VectorXcd x = dyn.partialPivLu().solve(e);
  return -w * w * x(n - 1);
}

TEST(ReduceModes, AllModesIsTheFullBuildingWithoutResidual) {
  const Building b = GradedTower();
  const ModalModel mm = ReduceModes(b, b.dofs());
  EXPECT_FALSE(mm.residual);
  EXPECT_EQ(mm.coordinates(), b.dofs());
  EXPECT_NEAR(mm.TopInputGain(), b.modes().b_r, 1e-12 * b.modes().b_r);
  Eigen::VectorXd w(4);
  w << 0.5, 3.0, 20.0, 200.0;
  const Eigen::VectorXcd h = TopAccelerationResponse(mm, w);
  for (int i = 0; i < 4; ++i) {
    const std::complex<double> direct = DirectResponse(b, w(i));
    EXPECT_LE(std::abs(h(i) - direct), 1e-9 * std::abs(direct)) << "w = " << w(i);
  }
}

TEST(ReduceModes, TheResidualKeepsTheTopStaticResponseAndTheInputGainExact) {
  const Building b = GradedTower();
  const int n = b.dofs();
  const Eigen::MatrixXd flex = b.stiffness().inverse();
  for (int r : {1, 3, 10, 30}) {
    const ModalModel mm = ReduceModes(b, r);
    ASSERT_TRUE(mm.residual) << r;
    EXPECT_EQ(mm.coordinates(), r + 1);
    // b_r = (M⁻¹)_nn: the TDC loop sees the full building's gain.
    EXPECT_NEAR(mm.TopInputGain(), b.modes().b_r, 1e-12 * b.modes().b_r) << r;
    // The top floor's static response to any load.
    const Eigen::RowVectorXd row = StaticTopRow(mm);
    EXPECT_LE((row - flex.row(n - 1)).norm(), 1e-10 * flex.row(n - 1).norm()) << r;
    // Every floor's static response to the top force.
    Eigen::VectorXd col = Eigen::VectorXd::Zero(n);
    for (int j = 0; j < mm.coordinates(); ++j) {
      col += mm.shapes.col(j) * mm.shapes(n - 1, j) / (mm.omega(j) * mm.omega(j));
    }
    EXPECT_LE((col - flex.col(n - 1)).norm(), 1e-10 * flex.col(n - 1).norm()) << r;
    // The residual sits above the kept modes and is damped like the truncated ones.
    EXPECT_GT(mm.omega(r), mm.omega(r - 1));
    EXPECT_NEAR(mm.xi(r), 0.02, 1e-12);
  }
}

TEST(ReduceModes, TenModesFollowTheFullResponseThroughTheLowModes) {
  const Building b = GradedTower();
  const ModalModel full = ReduceModes(b, b.dofs());
  const ModalModel ten = ReduceModes(b, 10);
  // Up to half the 10th frequency the reduced response is within 1 % of the full one.
  const double top = 0.5 * b.modes().omega_rad_s(9);
  Eigen::VectorXd w = Eigen::VectorXd::LinSpaced(400, 0.01, top);
  const Eigen::VectorXcd hf = TopAccelerationResponse(full, w);
  const Eigen::VectorXcd hr = TopAccelerationResponse(ten, w);
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    EXPECT_LE(std::abs(hr(i) - hf(i)), 0.01 * std::abs(hf(i))) << "w = " << w(i);
  }
}

TEST(ReduceModes, RefusesAModeCountOutsideTheBuilding) {
  const Building b = GradedTower(20);
  for (int r : {0, -1, 21}) {
    try {
      ReduceModes(b, r);
      FAIL() << r;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("building.modes = " + std::to_string(r)),
                std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("1..20"), std::string::npos) << e.what();
    }
  }
}

TEST(DiscretizeModal, AllModesStepLikeTheDenseModel) {
  const Building b = GradedTower(12);
  const int n = b.dofs();
  const ModalModel mm = ReduceModes(b, n);
  const double dt = 1e-3;
  const ModalStep step = DiscretizeModal(mm, dt);
  const DiscreteModel dense = DiscretizeZoh(b, dt);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(2 * n);
  Eigen::ArrayXd q = Eigen::ArrayXd::Zero(n), v = Eigen::ArrayXd::Zero(n);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(1 + n);
  for (int k = 0; k < 2000; ++k) {
    u(0) = 1e4 * std::sin(0.01 * k);
    u.tail(n).setConstant(3e3 * std::cos(0.003 * k));
    Eigen::VectorXd floors = u.tail(n);
    floors(n - 1) += u(0);
    const Eigen::ArrayXd p = (mm.shapes.transpose() * floors).array();
    z = dense.ad * z + dense.bd * u;
    const Eigen::ArrayXd q1 = step.a11 * q + step.a12 * v + step.b1 * p;
    v = step.a21 * q + step.a22 * v + step.b2 * p;
    q = q1;
  }
  const Eigen::VectorXd x = mm.shapes * q.matrix();
  const Eigen::VectorXd xd = mm.shapes * v.matrix();
  EXPECT_LE((x - z.head(n)).norm(), 1e-9 * z.head(n).norm());
  EXPECT_LE((xd - z.tail(n)).norm(), 1e-9 * z.tail(n).norm());
}

}  // namespace
}  // namespace amdtdc::model
