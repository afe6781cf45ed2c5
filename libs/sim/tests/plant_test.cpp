#include "amdtdc/sim/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "amdtdc/model/discretize.hpp"

namespace amdtdc::sim {
namespace {

model::Building TwoStory() {
  model::DampingSpec d;
  d.modal_ratios = {0.02, 0.02};
  return model::Building::Shear({20000, 20000}, {3e7, 2e7}, d);
}

TEST(Plant, DelaysCommandsByWholePeriods) {
  const model::DiscreteModel dm = model::DiscretizeZoh(TwoStory(), 0.001);
  const Plant plant(dm, ActuatorParams{2, 1e9}, 1);
  PlantState s = plant.InitialState();
  const double wind = 0.0;
  plant.Step(s, 100.0, &wind);
  EXPECT_EQ(plant.Output(s).applied_force_n, 0.0);
  plant.Step(s, 200.0, &wind);
  EXPECT_EQ(plant.Output(s).applied_force_n, 0.0);
  plant.Step(s, 300.0, &wind);
  EXPECT_EQ(plant.Output(s).applied_force_n, 100.0);
  EXPECT_EQ(plant.Output(s).k, 3);
}

}  // namespace
}  // namespace amdtdc::sim

namespace amdtdc::sim {
namespace {

TEST(Plant, ClampsToForceLimitAndRejectsNonFiniteCommands) {
  const model::DiscreteModel dm = model::DiscretizeZoh(TwoStory(), 0.001);
  const Plant plant(dm, ActuatorParams{0, 500.0}, 1);
  PlantState s = plant.InitialState();
  const double wind = 0.0;
  plant.Step(s, 1e6, &wind);
  EXPECT_EQ(plant.Output(s).applied_force_n, 500.0);
  plant.Step(s, std::nan(""), &wind);
  EXPECT_EQ(plant.Output(s).applied_force_n, 0.0);
  EXPECT_EQ(s.rejected_commands, 1);
  EXPECT_TRUE(std::isfinite(plant.Output(s).accel_mps2));
}

TEST(Plant, AccelerationSampleReflectsThePreviousPeriodsForce) {
  // ẍ(t_1⁻) = M⁻¹(f e_n − C ẋ(t_1) − K x(t_1)) with the force of the first period.
  const model::Building b = TwoStory();
  const model::DiscreteModel dm = model::DiscretizeZoh(b, 0.001);
  const Plant plant(dm, ActuatorParams{}, 1);
  PlantState s = plant.InitialState();
  const double wind = 0.0;
  plant.Step(s, 2000.0, &wind);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(2);
  f[1] = 2000.0;
  const Eigen::VectorXd a = b.mass().inverse() *
                            (f - b.damping() * s.z.tail(2) - b.stiffness() * s.z.head(2));
  EXPECT_NEAR(plant.Output(s).accel_mps2, a[1], 1e-12);
  EXPECT_EQ(plant.Output(s).applied_force_n, 2000.0);
}

}  // namespace
}  // namespace amdtdc::sim
