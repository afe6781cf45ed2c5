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

namespace amdtdc::sim {
namespace {

// A graded 12-storey shear building for the modal form.
model::Building Graded12() {
  std::vector<double> m(12, 2.0e4), k(12);
  for (int i = 0; i < 12; ++i) k[static_cast<std::size_t>(i)] = 4.0e7 - 1.5e6 * i;
  model::DampingSpec d;
  d.modal_ratios.assign(12, 0.02);
  return model::Building::Shear(m, k, d);
}

// Drives both plants with the same commands and wind and returns the largest relative gap of
// the top-floor outputs and of every floor's response.
double ModalAgainstDense(const WindInput& wind) {
  const model::Building b = Graded12();
  const Plant dense(model::DiscretizeZoh(b, 1e-3), ActuatorParams{}, wind);
  const Plant modal(model::ReduceModes(b, 12), 1e-3, ActuatorParams{}, wind);
  PlantState sd = dense.InitialState(), sm = modal.InitialState();
  FloorResponse fd = dense.MakeFloorResponse(), fm = modal.MakeFloorResponse();
  std::vector<double> row(static_cast<std::size_t>(wind.columns));
  double gap = 0.0;
  for (int k = 0; k < 3000; ++k) {
    for (std::size_t c = 0; c < row.size(); ++c) row[c] = 2e3 * std::sin(0.004 * k + 0.3 * c);
    const double f = 5e3 * std::cos(0.011 * k);
    dense.Step(sd, f, row.data(), &fd);
    modal.Step(sm, f, row.data(), &fm);
    const PlantOutput a = dense.Output(sd), o = modal.Output(sm);
    gap = std::max({gap, std::abs(a.disp_m - o.disp_m) / 1e-3,
                    std::abs(a.vel_mps - o.vel_mps) / 1e-3,
                    std::abs(a.accel_mps2 - o.accel_mps2) / 1e-2,
                    (fd.disp_m - fm.disp_m).norm() / 1e-3,
                    (fd.accel_mps2 - fm.accel_mps2).norm() / 1e-2});
  }
  // Scales: the responses are of order 1 mm, 1 cm/s²; a relative error ~1e-9 of them.
  return gap;
}

TEST(ModalPlant, AllModesMatchTheDenseFormForEveryWindInput) {
  EXPECT_LT(ModalAgainstDense(WindInput{1, {}}), 1e-8);
  EXPECT_LT(ModalAgainstDense(WindInput{12, {}}), 1e-8);
  std::vector<double> profile(12);
  for (int i = 0; i < 12; ++i) profile[static_cast<std::size_t>(i)] = std::pow((i + 1) / 12.0, 0.3);
  EXPECT_LT(ModalAgainstDense(WindInput{1, profile}), 1e-8);
}

TEST(ModalPlant, PartialStepsComposeToTheFullStep) {
  const model::Building b = Graded12();
  const Plant plant(model::ReduceModes(b, 4), 1e-3, ActuatorParams{}, WindInput{1, {}});
  const Plant::PartialSteps parts = plant.MakePartialSteps(b, 10);
  ASSERT_EQ(parts.modal.size(), 11u);
  EXPECT_TRUE(parts.pow2.empty());
  PlantState whole = plant.InitialState(), split = plant.InitialState();
  const double wind = 1500.0;
  for (int k = 0; k < 500; ++k) {
    plant.Step(whole, 2e3, &wind);
    plant.AdvancePartial(split, parts, 333, 2e3, &wind);
    plant.AdvancePartial(split, parts, 1024 - 333, 2e3, &wind);
    plant.CompleteSample(split, 2e3, &wind);
  }
  EXPECT_LE((whole.z - split.z).norm(), 1e-12 * whole.z.norm());
  EXPECT_NEAR(plant.Output(whole).accel_mps2, plant.Output(split).accel_mps2,
              1e-10 * std::abs(plant.Output(whole).accel_mps2));
}

TEST(ModalPlant, AReducedPlantHoldsTheStaticTopResponseAndTheInputGain) {
  const model::Building b = Graded12();
  const Plant plant(model::ReduceModes(b, 3), 1e-3, ActuatorParams{}, WindInput{1, {}});
  PlantState s = plant.InitialState();
  const double wind = 0.0;
  // The first sample after a force step jumps by b_r times the step (the full gain).
  plant.Step(s, 0.0, &wind);
  plant.Step(s, 1e4, &wind);
  EXPECT_NEAR(plant.Output(s).accel_mps2, 1e4 * b.modes().b_r, 2e-3 * 1e4 * b.modes().b_r);
  // Held long enough the top settles at the full building's static deflection.
  for (int k = 0; k < 400000; ++k) plant.Step(s, 1e4, &wind);
  const double exact = 1e4 * b.stiffness().inverse()(11, 11);
  EXPECT_NEAR(plant.Output(s).disp_m, exact, 1e-6 * exact);
}

}  // namespace
}  // namespace amdtdc::sim
