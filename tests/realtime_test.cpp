// Realtime pacing (label `timing`): the loop on the wall clock at 1 kHz, five processes.
#include <gtest/gtest.h>

#include <cmath>

#include "test_util.hpp"

namespace amdtdc::testing {
namespace {

TEST(Realtime, TwentySecondsAtRatioOneAreStableAndControlled) {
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
  // Late commands are counted, never more than one per sample. How few they are depends on
  // the host's wake-up latency (bench/RESULTS.md: < 1e-3 on a quiet machine, a few % on a
  // stalling CI host), so the fraction is a benchmark figure, not a test bound.
  const double late = JsonNumber(summary, "late_commands");
  EXPECT_GE(late, 0.0);
  EXPECT_LE(late, samples);
  // Control works on the wall clock: the building moves far less than its uncontrolled twin
  // (lockstep at b̂/b = 1 gives 0.05 over these 20 s, deterministically; a stalling host holds
  // the force for milliseconds and raises that, but not near 1). The realtime/lockstep
  // agreement is measured by the bench.
  const double rt_norm = JsonNumber(summary, "normalized_peak_accel");
  const double ls_norm = JsonNumber(ReadAll(dir / "lockstep/summary.json"), "normalized_peak_accel");
  EXPECT_LT(rt_norm, 0.5) << "realtime " << rt_norm << " vs lockstep " << ls_norm;
  EXPECT_LT(ls_norm, 0.06);
}

}  // namespace
}  // namespace amdtdc::testing
