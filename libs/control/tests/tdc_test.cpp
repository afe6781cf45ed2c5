#include "amdtdc/control/tdc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace amdtdc::control {
namespace {

constexpr double kTol = 1e-12;

TEST(TdcController, ImplementsEquation17WithAlignedForce) {
  TdcParams p{.bhat_per_kg = 2.5e-4, .ref_freq_hz = 0.1, .ref_damping = 1.0};
  TdcController c(p);
  TdcState s{.last_command_n = 999.0};  // ignored in aligned mode
  Measurement m{.k = 7, .disp_m = 0.01, .vel_mps = -0.02, .accel_mps2 = 0.3,
                .applied_force_n = 100.0};
  const double wm = 2 * std::numbers::pi * 0.1;
  const double expected = 100.0 + (1 / 2.5e-4) * (-0.3 - wm * wm * 0.01 + 2 * wm * 0.02);
  EXPECT_NEAR(c.Update(s, m), expected, kTol * std::abs(expected));
  EXPECT_NEAR(s.last_command_n, expected, kTol * std::abs(expected));
}

TEST(TdcController, PaperModeUsesOwnLastCommand) {
  TdcController c({.bhat_per_kg = 1e-4, .tde = TdeMode::kPaper});
  TdcState s{.last_command_n = 50.0};
  Measurement m{.accel_mps2 = 0.001, .applied_force_n = -1e6};
  EXPECT_NEAR(c.Update(s, m), 50.0 - 0.001 / 1e-4, kTol);
}

TEST(TdcController, AtRestCommandsNothing) {
  TdcController c({.bhat_per_kg = 1e-4});
  TdcState s;
  EXPECT_EQ(c.Update(s, Measurement{}), 0.0);
}

TEST(TdcController, RejectsNonPositiveGain) {
  EXPECT_THROW(TdcController({.bhat_per_kg = 0.0}), std::invalid_argument);
}

TEST(StabilityBound, IsHalfTheTrueGain) {
  EXPECT_TRUE(SatisfiesStabilityBound(0.51, 1.0));
  EXPECT_FALSE(SatisfiesStabilityBound(0.5, 1.0));
  EXPECT_FALSE(SatisfiesStabilityBound(0.49, 1.0));
}

}  // namespace
}  // namespace amdtdc::control
