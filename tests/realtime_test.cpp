// Realtime pacing (label `timing`): the loop on the wall clock at 1 kHz, five processes.
#include <gtest/gtest.h>

#include <cmath>

#include "test_util.hpp"

namespace amdtdc::testing {
namespace {

TEST(Realtime, TwentySecondsAtRatioOneAreStableWithFewLateCommands) {
  const fs::path dir = TempDir("realtime20");
  const std::string common = " --duration 20 --no-figures --config " + kPreset.string() +
                             " --set controller.bhat_over_b=1";
  const Result rt = RunBin("amdtdc", "launch --mode realtime --domain " +
                                         std::to_string(UniqueDomain(21)) + common + " --out " +
                                         (dir / "realtime").string());
  ASSERT_EQ(rt.exit_code, 0) << rt.output;
  const Result ls = RunBin("amdtdc", "launch --mode lockstep --domain " +
                                         std::to_string(UniqueDomain(22)) + common + " --out " +
                                         (dir / "lockstep").string());
  ASSERT_EQ(ls.exit_code, 0) << ls.output;
  const std::string summary = ReadAll(dir / "realtime/summary.json");
  EXPECT_NE(summary.find("\"stable\": true"), std::string::npos) << summary;
  const double samples = JsonNumber(summary, "samples");
  EXPECT_EQ(samples, 20000.0);
  // Every command lands part of a period late (transport delay); under 1 % a whole period.
  EXPECT_LT(JsonNumber(summary, "late_commands"), 0.01 * samples) << rt.output;
  // The time-aligned estimate keeps realtime control close to lockstep's. On a quiet machine
  // the normalised peaks are ~1 % apart (the 20 % target is measured by `deploy/bench.sh
  // loop`); stalls of a shared VM hold the force for milliseconds and move the peak of the
  // nearly still building, so one run asserts a factor of 2.
  const double rt_norm = JsonNumber(summary, "normalized_peak_accel");
  const double ls_norm = JsonNumber(ReadAll(dir / "lockstep/summary.json"), "normalized_peak_accel");
  EXPECT_LT(rt_norm, 2.0 * ls_norm) << "realtime " << rt_norm << " vs lockstep " << ls_norm;
}

}  // namespace
}  // namespace amdtdc::testing
