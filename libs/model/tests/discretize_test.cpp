#include "amdtdc/model/discretize.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace amdtdc::model {
namespace {

constexpr double kStepRelTol = 1e-10;
constexpr double kFeedthroughRelTol = 1e-12;
constexpr double kIntegralRelTol = 1e-9;
constexpr double kSameColumnRelTol = 1e-13;
constexpr double kDt = 1e-3;

DampingSpec ModalRatios(std::vector<double> ratios) {
  DampingSpec d;
  d.modal_ratios = std::move(ratios);
  return d;
}

// Damped SDOF m ẍ + c ẋ + k x = p (p constant) from x0, v0: closed form.
struct Sdof {
  double m, k, xi, x0, v0, p;
  double omega() const { return std::sqrt(k / m); }
  double StaticX() const { return p / k; }
  void At(double t, double& x, double& v) const {
    const double sigma = xi * omega();
    const double wd = omega() * std::sqrt(1.0 - xi * xi);
    const double a = x0 - StaticX();
    const double b = (v0 + sigma * a) / wd;
    const double decay = std::exp(-sigma * t);
    x = StaticX() + decay * (a * std::cos(wd * t) + b * std::sin(wd * t));
    v = decay * (v0 * std::cos(wd * t) - (sigma * b + wd * a) * std::sin(wd * t));
  }
};

TEST(DiscretizeZoh, SingleFloorMatchesClosedFormStepResponse) {
  const double control_n = 1.5e3;
  const double wind_n = -4e2;
  const Sdof sdof{2e4, 8e6, 0.05, 1e-3, -2e-2, control_n + wind_n};
  const Building b = Building::Shear({sdof.m}, {sdof.k}, ModalRatios({sdof.xi}));
  const DiscreteModel d = DiscretizeZoh(b, kDt);
  ASSERT_EQ(d.ad.rows(), 2);
  ASSERT_EQ(d.bd.cols(), 2);

  // Bounds on |x| and |v| over the response, for errors relative to the motion's size.
  const double x_scale = std::abs(sdof.StaticX()) + std::abs(sdof.x0 - sdof.StaticX()) +
                         std::abs(sdof.v0) / sdof.omega();
  const double v_scale = x_scale * sdof.omega();
  const Eigen::Vector2d u(control_n, wind_n);
  Eigen::Vector2d z(sdof.x0, sdof.v0);
  for (const int steps : {1, 5000}) {
    Eigen::Vector2d zk = z;
    for (int s = 0; s < steps; ++s) zk = d.ad * zk + d.bd * u;
    double x = 0.0, v = 0.0;
    sdof.At(steps * kDt, x, v);
    EXPECT_NEAR(zk(0), x, kStepRelTol * x_scale) << "after " << steps << " steps";
    EXPECT_NEAR(zk(1), v, kStepRelTol * v_scale) << "after " << steps << " steps";
  }
}

Building CoupledThreeFloors() {
  Eigen::MatrixXd m(3, 3);
  m << 2.0e4, 1.0e3, 0.0,   //
      1.0e3, 1.8e4, 2.0e3,  //
      0.0, 2.0e3, 1.5e4;
  return Building::FromMatrices(m, ShearStiffnessMatrix({3e7, 2.5e7, 2e7}),
                                ModalRatios({0.02, 0.03, 0.04}));
}

TEST(DiscretizeZoh, AccelerationFeedthroughIsNewtonsLaw) {
  const Building b = CoupledThreeFloors();
  const DiscreteModel d = DiscretizeZoh(b, kDt);
  Eigen::VectorXd x(3), v(3), u(4);
  x << 1e-3, -2e-3, 4e-3;
  v << 3e-2, 1e-2, -5e-2;
  u << 2e3, 1e2, -3e2, 5e2;  // [f; F_1; F_2; F_3]
  Eigen::VectorXd z(6);
  z << x, v;

  Eigen::VectorXd force = u.tail(3);
  force(2) += u(0);
  force -= b.damping() * v + b.stiffness() * x;
  const Eigen::VectorXd expected = b.mass().fullPivLu().solve(force);
  const Eigen::VectorXd accel = d.ca * z + d.da * u;
  EXPECT_LE((accel - expected).norm(), kFeedthroughRelTol * expected.norm());
}

TEST(DiscretizeZoh, InputMatrixIsTheIntegralOfTheExponential) {
  // A is invertible (K, M positive definite), so ∫₀^dt e^{As} ds B = A⁻¹ (Ad − I) B.
  const Building b = CoupledThreeFloors();
  const DiscreteModel d = DiscretizeZoh(b, kDt);
  Eigen::MatrixXd a, bc;
  ContinuousStateSpace(b, a, bc);
  const Eigen::MatrixXd expected =
      a.fullPivLu().solve((d.ad - Eigen::MatrixXd::Identity(6, 6)) * bc);
  EXPECT_LE((d.bd - expected).norm(), kIntegralRelTol * expected.norm());
  EXPECT_EQ(d.n, 3);
  EXPECT_EQ(d.dt_s, kDt);
  EXPECT_EQ(d.ca, a.bottomRows(3));
  EXPECT_EQ(d.da, bc.bottomRows(3));
}

TEST(DiscretizeZoh, ControlColumnIsTheTopFloorForce) {
  const Building b = CoupledThreeFloors();
  const DiscreteModel d = DiscretizeZoh(b, kDt);
  EXPECT_LE((d.bd.col(0) - d.bd.col(3)).norm(), kSameColumnRelTol * d.bd.col(3).norm());
}

TEST(DiscretizeZoh, RejectsNonPositivePeriod) {
  const Building b = CoupledThreeFloors();
  for (const double dt : {0.0, -1e-3}) {
    try {
      DiscretizeZoh(b, dt);
      ADD_FAILURE() << "no exception for dt = " << dt;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), std::string("DiscretizeZoh: dt_s = ") +
                                           (dt == 0.0 ? "0" : "-0.001") +
                                           ": must be finite and > 0");
    }
  }
}

}  // namespace
}  // namespace amdtdc::model
