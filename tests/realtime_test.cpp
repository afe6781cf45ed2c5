// Realtime pacing (label `timing`): the loop on the wall clock at 1 kHz, five processes.
#include <gtest/gtest.h>

#include <cmath>

#include "test_util.hpp"

namespace amdtdc::testing {
namespace {

TEST(Realtime, TwentySecondsAtRatioOneAreStableAndControlled) {
  const fs::path dir = TempDir("realtime20");
  const std::string common = " --duration 20 --no-figures --config " + kPreset.string() +
                             " --set controller.bhat_over_b=1"
                             // This test is about control on the wall clock, not the fail-safe
                             // (tests/faults): watchdogs of 50 ms, so that the host's own
                             // stalls of 5-15 ms do not trip it.
                             " --set safety.command_timeout_s=0.05"
                             " --set safety.measurement_gap_s=0.05";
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
  // Control works on the wall clock: the building moves far less than its uncontrolled twin.
  // Judged by RMS: on a host whose wake-ups stall for 5 ms or more, the fail-safe trips now
  // and then with every service healthy (docs/safety.md), and each release of the force jolts
  // the top floor for tens of milliseconds, which sets the peak but hardly the RMS (lockstep
  // at b̂/b = 1 gives 0.05 for both over these 20 s; the realtime/lockstep agreement is
  // measured by the bench).
  const double rt_rms = JsonNumber(summary, "normalized_rms_accel");
  const double ls_rms = JsonNumber(ReadAll(dir / "lockstep/summary.json"), "normalized_rms_accel");
  EXPECT_LT(rt_rms, 0.5) << "realtime " << rt_rms << " vs lockstep " << ls_rms << "\n" << rt.output;
  EXPECT_LT(ls_rms, 0.1);
}

}  // namespace
}  // namespace amdtdc::testing
