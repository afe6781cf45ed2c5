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

namespace amdtdc::sim {
namespace {

TEST(Plant, PartialStepsComposeToTheFullStep) {
  // Splitting a period at 307/1024 dt with the same force and wind equals one full step.
  const model::Building b = TwoStory();
  const model::DiscreteModel dm = model::DiscretizeZoh(b, 0.001);
  const Plant plant(dm, ActuatorParams{}, 1);
  const auto parts = plant.MakePartialSteps(b, 10);
  EXPECT_EQ(parts.pow2.size(), 11u);  // 11 exponentials, not one per unit
  PlantState full = plant.InitialState(), split = plant.InitialState();
  const double wind = 500.0;
  for (int k = 0; k < 50; ++k) {
    plant.Step(full, 1000.0, &wind);
    plant.AdvancePartial(split, parts, 307, 1000.0, &wind);
    plant.AdvancePartial(split, parts, 1024 - 307, 1000.0, &wind);
    plant.CompleteSample(split, 1000.0, &wind);
  }
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(split.z[i], full.z[i], 1e-12 * full.z.norm());
  EXPECT_NEAR(split.accel_top_mps2, full.accel_top_mps2, 1e-12);
  EXPECT_EQ(split.k, full.k);
}

TEST(Plant, ForceSwitchMidPeriodLiesBetweenOldAndNewForce) {
  const model::Building b = TwoStory();
  const model::DiscreteModel dm = model::DiscretizeZoh(b, 0.001);
  const Plant plant(dm, ActuatorParams{}, 1);
  const auto parts = plant.MakePartialSteps(b, 2);
  const double wind = 0.0;
  PlantState early = plant.InitialState(), late = plant.InitialState(),
             mid = plant.InitialState();
  plant.Step(early, 1000.0, &wind);
  plant.Step(late, 0.0, &wind);
  plant.AdvancePartial(mid, parts, 2, 0.0, &wind);
  plant.AdvancePartial(mid, parts, 2, 1000.0, &wind);
  plant.CompleteSample(mid, 1000.0, &wind);
  EXPECT_GT(mid.z[3], late.z[3]);
  EXPECT_LT(mid.z[3], early.z[3]);
}

TEST(Plant, APartOfAnyLengthEqualsItsOwnExponential) {
  // 1 unit, 2^b units, and awkward sums of them against the exponential of the part itself.
  const model::Building b = TwoStory();
  const model::DiscreteModel dm = model::DiscretizeZoh(b, 0.001);
  const Plant plant(dm, ActuatorParams{}, 1);
  const auto parts = plant.MakePartialSteps(b, 10);
  const double wind = 300.0;
  for (const int units : {1, 2, 511, 512, 700, 1023, 1024}) {
    PlantState a = plant.InitialState();
    a.z << 0.01, 0.02, -0.1, 0.3;
    PlantState ref = a;
    plant.AdvancePartial(a, parts, units, 800.0, &wind);
    const model::DiscreteModel own = model::DiscretizeZoh(b, 0.001 * units / 1024.0);
    Eigen::VectorXd u(3);
    u << 800.0, wind, wind;
    const Eigen::VectorXd z = own.ad * ref.z + own.bd * u;
    EXPECT_LE((a.z - z).norm(), 1e-12 * z.norm()) << units << " units";
  }
}

}  // namespace
}  // namespace amdtdc::sim
