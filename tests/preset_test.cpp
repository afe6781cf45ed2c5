// The paper preset against the physics facts it must reproduce.
#include <gtest/gtest.h>

#include <filesystem>

#include "amdtdc/sim/setup.hpp"

namespace {

const std::filesystem::path kPreset =
    std::filesystem::path(AMDTDC_SOURCE_DIR) / "deploy/scenarios/paper-5dof.yaml";

TEST(PaperPreset, FrequenciesAndDampingEqualTable1) {
  const auto s = amdtdc::sim::BuildSetup(amdtdc::config::LoadScenario(kPreset, {}), false);
  const double freq[5] = {0.52, 1.73, 2.95, 3.68, 5.38};
  const double damping[5] = {0.0198, 0.0201, 0.0198, 0.0193, 0.0198};
  const auto& modes = s.building.modes();
  for (int j = 0; j < 5; ++j) {
    // The stored stiffnesses carry 12 significant digits.
    EXPECT_NEAR(modes.frequency_hz[j], freq[j], 1e-10 * freq[j]) << "mode " << j + 1;
    EXPECT_NEAR(modes.damping_ratio[j], damping[j], 1e-12) << "mode " << j + 1;
  }
}

TEST(PaperPreset, TrueGainIsOneOverTopMassAndPaperGainIsFiveTimesIt) {
  const auto s = amdtdc::sim::BuildSetup(amdtdc::config::LoadScenario(kPreset, {}), false);
  EXPECT_NEAR(s.b_true_per_kg, 1.0 / 20000.0, 1e-12 / 20000.0);
  EXPECT_NEAR(s.tdc.bhat_per_kg, 5.0 / 20000.0, 1e-12 / 20000.0);
}

}  // namespace
