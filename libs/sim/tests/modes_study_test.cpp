#include "amdtdc/sim/modes_study.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "amdtdc/common/error.hpp"

namespace amdtdc::sim {
namespace {

SimSetup ShortPreset() {
  const auto preset = std::filesystem::path(AMDTDC_SOURCE_DIR) / "deploy/scenarios/paper-5dof.yaml";
  return BuildSetup(config::LoadScenario(preset, {{"sim.duration_s", "40"}}), false);
}

TEST(StudyModes, NeedsTheSmallestCountWithinTheAccuracy) {
  const SimSetup setup = ShortPreset();
  int calls = 0;
  const ModeStudy study =
      StudyModes(setup, {1, 2, 3, 4, 5}, 0.01, 10.0, [&](int done, int total) {
        ++calls;
        EXPECT_EQ(total, 6);
        EXPECT_EQ(done, calls);
      });
  EXPECT_EQ(calls, 6);
  ASSERT_EQ(study.rows.size(), 5u);
  // All five modes are the full building: nothing differs.
  EXPECT_EQ(study.rows[4].WorstRunError(), 0.0);
  EXPECT_EQ(study.rows[4].response_error, 0.0);
  // One mode and its residual cannot follow the paper building's spread-out modes to 1 %.
  EXPECT_GT(study.rows[0].response_error, 0.01);
  for (const ModeCountRow& row : study.rows) {
    if (row.modes < study.needed) {
      EXPECT_GT(row.WorstRunError(), 0.01) << row.modes;
    } else if (row.modes == study.needed) {
      EXPECT_LE(row.WorstRunError(), 0.01) << row.modes;
    }
  }
  EXPECT_GT(study.full.uncontrolled.rms_top_accel_mps2, 0.0);
}

TEST(StudyModes, RefusesBadArguments) {
  const SimSetup setup = ShortPreset();
  EXPECT_THROW(StudyModes(setup, {1}, 0.0, 10.0), InputError);
  EXPECT_THROW(StudyModes(setup, {1}, 1.5, 10.0), InputError);
  EXPECT_THROW(StudyModes(setup, {1}, 0.01, -1.0), InputError);
  try {
    StudyModes(setup, {6}, 0.01, 10.0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("outside 1..5"), std::string::npos) << e.what();
  }
}

TEST(DefaultModeCounts, StopBelowTheBuilding) {
  EXPECT_EQ(DefaultModeCounts(5), (std::vector<int>{1, 2, 3, 4}));
  const std::vector<int> c = DefaultModeCounts(200);
  EXPECT_EQ(c.back(), 150);
  EXPECT_TRUE(std::is_sorted(c.begin(), c.end()));
}

}  // namespace
}  // namespace amdtdc::sim
