#include "amdtdc/safety/measurement_monitor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "amdtdc/common/alloc_counter.hpp"

namespace amdtdc::safety {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr double kDt = 1e-3;  // s, 1 kHz sampling
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Top-floor motion of a sinusoidal acceleration a(t) = A sin(2π f t + φ), with the matching
/// displacement and velocity, at sample k.
SampleIn Sine(std::uint64_t k, double amplitude_mps2, double freq_hz, double phase = 0.0) {
  const double w = 2.0 * std::numbers::pi * freq_hz;
  const double arg = w * static_cast<double>(k) * kDt + phase;
  return {.k = k,
          .disp_m = -amplitude_mps2 / (w * w) * std::sin(arg),
          .vel_mps = -amplitude_mps2 / w * std::cos(arg),
          .accel_mps2 = amplitude_mps2 * std::sin(arg),
          .applied_force_n = 100.0 * std::sin(arg),
          .quality = 0};
}

SampleIn Smooth(std::uint64_t k) { return Sine(k, 0.7, 1.0); }

/// Feeds one sample per 1 ms: sample k arrives at k ms.
struct Stream {
  explicit Stream(const MonitorParams& p = MonitorParams{}) : monitor(p) {}

  SampleVerdict Push(SampleIn s) {
    ++k;
    t = static_cast<std::int64_t>(k) * kMs;
    s.k = k;
    return monitor.Check(s, t);
  }
  SampleVerdict PushSmooth() { return Push(Smooth(k + 1)); }

  MeasurementMonitor monitor;
  std::uint64_t k = 0;
  std::int64_t t = 0;
};

std::string InvalidMessage(const MonitorParams& p) {
  try {
    Validate(p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// ---------------------------------------------------------------- parameters, names

TEST(MonitorParams, DefaultsAreValid) {
  EXPECT_NO_THROW(Validate(MonitorParams{}));
  MonitorParams p;
  p.max_abs_accel_mps2 = kInf;
  p.spike_mps2 = kInf;
  p.readmit_ns = 0;
  p.stuck_samples = 2;
  EXPECT_NO_THROW(Validate(p));
}

TEST(MonitorParams, ErrorsNameTheFieldValueAndRange) {
  struct Case {
    void (*mutate)(MonitorParams&);
    const char* needle;
  };
  const Case cases[] = {
      {[](MonitorParams& q) { q.max_abs_accel_mps2 = 0; }, "max_abs_accel_mps2 = 0 must be > 0"},
      {[](MonitorParams& q) { q.max_abs_disp_m = -1; }, "max_abs_disp_m = -1 must be > 0"},
      {[](MonitorParams& q) { q.max_abs_vel_mps = kNaN; }, "max_abs_vel_mps = nan"},
      {[](MonitorParams& q) { q.max_abs_force_n = 0; }, "max_abs_force_n = 0"},
      {[](MonitorParams& q) { q.spike_mps2 = 0; }, "spike_mps2 = 0"},
      {[](MonitorParams& q) { q.stuck_samples = 1; }, "stuck_samples = 1 must be >= 2"},
      {[](MonitorParams& q) { q.gap_ns = 0; }, "gap_ns = 0 must be > 0"},
      {[](MonitorParams& q) { q.readmit_ns = -5; }, "readmit_ns = -5 must be >= 0"},
  };
  for (const Case& c : cases) {
    MonitorParams q;
    c.mutate(q);
    const std::string msg = InvalidMessage(q);
    EXPECT_NE(msg.find(c.needle), std::string::npos)
        << "expected '" << c.needle << "' in '" << msg << "'";
    EXPECT_EQ(msg.rfind("MonitorParams.", 0), 0u) << msg;
  }
  MonitorParams bad;
  bad.gap_ns = 0;
  EXPECT_THROW(MeasurementMonitor{bad}, std::invalid_argument);
}

TEST(SampleFaultName, NamesEveryFault) {
  EXPECT_STREQ(SampleFaultName(SampleFault::kNone), "none");
  EXPECT_STREQ(SampleFaultName(SampleFault::kBadQuality), "bad_quality");
  EXPECT_STREQ(SampleFaultName(SampleFault::kNonFinite), "non_finite");
  EXPECT_STREQ(SampleFaultName(SampleFault::kOutOfRange), "out_of_range");
  EXPECT_STREQ(SampleFaultName(SampleFault::kSpike), "spike");
  EXPECT_STREQ(SampleFaultName(SampleFault::kStuck), "stuck");
  EXPECT_STREQ(SampleFaultName(SampleFault::kGap), "gap");
  EXPECT_STREQ(SampleFaultName(SampleFault::kCount), "unknown");
}

// ---------------------------------------------------------------- clean streams

TEST(MeasurementMonitor, RealisticSinusoidsAreNeverFlagged) {
  for (const double freq_hz : {0.2, 0.5, 1.0, 2.0, 3.3, 5.0}) {
    for (const double phase : {0.0, 1.0, 2.5}) {
      Stream s;
      for (int i = 0; i < 10'000; ++i) {
        const SampleVerdict v = s.Push(Sine(s.k + 1, 0.7, freq_hz, phase));
        ASSERT_TRUE(v.usable) << freq_hz << " Hz, sample " << s.k << ": "
                              << SampleFaultName(v.fault);
        ASSERT_TRUE(s.monitor.trusted(s.t));
      }
      for (int f = 1; f < static_cast<int>(SampleFault::kCount); ++f) {
        EXPECT_EQ(s.monitor.count(static_cast<SampleFault>(f)), 0u);
      }
      EXPECT_EQ(s.monitor.last_fault_ns(), -1);
    }
  }
}

TEST(MeasurementMonitor, TwoToneSignalIsNeverFlagged) {
  Stream s;
  for (int i = 0; i < 20'000; ++i) {
    const SampleIn lo = Sine(s.k + 1, 0.35, 0.2);
    const SampleIn hi = Sine(s.k + 1, 0.35, 5.0, 0.3);
    const SampleVerdict v = s.Push({.disp_m = lo.disp_m + hi.disp_m,
                                    .vel_mps = lo.vel_mps + hi.vel_mps,
                                    .accel_mps2 = lo.accel_mps2 + hi.accel_mps2,
                                    .applied_force_n = 0.0});
    ASSERT_TRUE(v.usable) << s.k << ": " << SampleFaultName(v.fault);
  }
}

TEST(MeasurementMonitor, NotTrustedBeforeTheFirstSampleThenTrustedIfClean) {
  Stream s;
  EXPECT_FALSE(s.monitor.trusted(0));
  EXPECT_EQ(s.monitor.active(), SampleFault::kNone);
  EXPECT_TRUE(s.PushSmooth().usable);
  EXPECT_TRUE(s.monitor.trusted(s.t));
}

// ---------------------------------------------------------------- per-sample faults

TEST(MeasurementMonitor, SpikeOnASinusoidIsDetectedForOneSample) {
  for (const double jump : {10.0, -10.0}) {
    Stream s;
    for (int i = 0; i < 499; ++i) ASSERT_TRUE(s.PushSmooth().usable);
    SampleIn spiked = Smooth(s.k + 1);
    spiked.accel_mps2 += jump;
    const SampleVerdict v = s.Push(spiked);
    EXPECT_FALSE(v.usable);
    EXPECT_EQ(v.fault, SampleFault::kSpike);
    EXPECT_TRUE(v.raised);
    EXPECT_EQ(s.monitor.active(), SampleFault::kSpike);
    EXPECT_EQ(s.monitor.last_fault_ns(), 500 * kMs);
    EXPECT_TRUE(s.PushSmooth().usable);  // judged against sample 499, not the spike
    EXPECT_EQ(s.monitor.active(), SampleFault::kNone);
    EXPECT_EQ(s.monitor.count(SampleFault::kSpike), 1u);
  }
}

TEST(MeasurementMonitor, SpikeThresholdIsStrict) {
  Stream s;
  s.Push({.disp_m = 0.0, .vel_mps = 0.0, .accel_mps2 = 0.0});
  EXPECT_TRUE(s.Push({.disp_m = 0.001, .vel_mps = 0.0, .accel_mps2 = 1.0}).usable);
  const SampleVerdict v = s.Push({.disp_m = 0.002, .vel_mps = 0.0, .accel_mps2 = 2.0 + 1e-9});
  EXPECT_EQ(v.fault, SampleFault::kSpike);
}

TEST(MeasurementMonitor, SpikeIsJudgedAgainstTheLastUsableSample) {
  Stream s;
  s.Push({.disp_m = 0.0, .accel_mps2 = 0.0});
  EXPECT_EQ(s.Push({.disp_m = 0.1, .accel_mps2 = 5.0, .quality = 1}).fault,
            SampleFault::kBadQuality);
  EXPECT_TRUE(s.Push({.disp_m = 0.2, .accel_mps2 = 0.5}).usable);  // vs 0.0, not 5.0
  EXPECT_EQ(s.Push({.disp_m = 0.3, .accel_mps2 = 1.6}).fault, SampleFault::kSpike);  // vs 0.5
  EXPECT_TRUE(s.Push({.disp_m = 0.4, .accel_mps2 = 1.4}).usable);                    // vs 0.5
}

TEST(MeasurementMonitor, GenuineStepIsAcceptedOnceTheReferenceLeavesTheWindow) {
  Stream s;
  for (int i = 0; i < 99; ++i) s.Push({.disp_m = 1e-4 * i, .accel_mps2 = 0.0});  // k = 1..99
  for (std::uint64_t k = 100; k <= 109; ++k) {
    const SampleVerdict v = s.Push({.disp_m = 1e-3 * static_cast<double>(k), .accel_mps2 = 5.0});
    EXPECT_EQ(v.fault, SampleFault::kSpike) << "k = " << k;
    EXPECT_EQ(v.raised, k == 100);
  }
  EXPECT_TRUE(s.Push({.disp_m = 0.5, .accel_mps2 = 5.0}).usable);  // k = 110: 11 after 99
  EXPECT_TRUE(s.Push({.disp_m = 0.6, .accel_mps2 = 5.2}).usable);
  EXPECT_EQ(s.monitor.count(SampleFault::kSpike), 10u);
}

TEST(MeasurementMonitor, SpikeWindowIsMeasuredInSampleNumbers) {
  MeasurementMonitor m{MonitorParams{}};
  m.Check({.k = 1, .accel_mps2 = 0.0}, kMs);
  EXPECT_EQ(m.Check({.k = 11, .disp_m = 0.1, .accel_mps2 = 5.0}, 2 * kMs).fault,
            SampleFault::kSpike);
  MeasurementMonitor n{MonitorParams{}};
  n.Check({.k = 1, .accel_mps2 = 0.0}, kMs);
  EXPECT_TRUE(n.Check({.k = 12, .disp_m = 0.1, .accel_mps2 = 5.0}, 2 * kMs).usable);
}

TEST(MeasurementMonitor, StuckIsRaisedExactlyAtTheFiftiethIdenticalSample) {
  Stream s;
  s.PushSmooth();
  const SampleIn frozen{.disp_m = 0.01, .vel_mps = 0.02, .accel_mps2 = 0.1};
  for (int i = 1; i <= 49; ++i) {
    SampleIn x = frozen;
    x.applied_force_n = i;  // the force is not part of the stuck test
    ASSERT_TRUE(s.Push(x).usable) << "identical sample " << i;
  }
  const SampleVerdict v50 = s.Push(frozen);
  EXPECT_FALSE(v50.usable);
  EXPECT_EQ(v50.fault, SampleFault::kStuck);
  EXPECT_TRUE(v50.raised);
  EXPECT_EQ(s.monitor.active(), SampleFault::kStuck);
  for (int i = 51; i <= 60; ++i) {
    const SampleVerdict v = s.Push(frozen);
    EXPECT_EQ(v.fault, SampleFault::kStuck) << "identical sample " << i;
    EXPECT_FALSE(v.raised);
  }
  EXPECT_EQ(s.monitor.count(SampleFault::kStuck), 11u);
  SampleIn moved = frozen;
  moved.vel_mps = 0.0200001;
  EXPECT_TRUE(s.Push(moved).usable);
  EXPECT_EQ(s.monitor.active(), SampleFault::kNone);
}

TEST(MeasurementMonitor, StuckNeedsAccelDispAndVelAllIdentical) {
  for (int varying = 0; varying < 3; ++varying) {
    Stream s;
    for (int i = 0; i < 200; ++i) {
      SampleIn x{.disp_m = 0.01, .vel_mps = 0.02, .accel_mps2 = 0.1};
      const double d = 1e-6 * (i % 2);
      (varying == 0 ? x.disp_m : varying == 1 ? x.vel_mps : x.accel_mps2) += d;
      ASSERT_TRUE(s.Push(x).usable) << "varying " << varying << ", sample " << i;
    }
  }
}

TEST(MeasurementMonitor, StuckCountIsBrokenByADifferentSample) {
  Stream s;
  const SampleIn frozen{.disp_m = 0.01, .vel_mps = 0.02, .accel_mps2 = 0.1};
  for (int i = 0; i < 49; ++i) ASSERT_TRUE(s.Push(frozen).usable);
  ASSERT_TRUE(s.Push({.disp_m = 0.011, .vel_mps = 0.02, .accel_mps2 = 0.1}).usable);
  for (int i = 0; i < 49; ++i) ASSERT_TRUE(s.Push(frozen).usable);
  EXPECT_EQ(s.Push(frozen).fault, SampleFault::kStuck);
}

TEST(MeasurementMonitor, StuckSamplesParameterIsHonoured) {
  MonitorParams p;
  p.stuck_samples = 3;
  Stream s(p);
  const SampleIn frozen{.disp_m = 0.01};
  EXPECT_TRUE(s.Push(frozen).usable);
  EXPECT_TRUE(s.Push(frozen).usable);
  EXPECT_EQ(s.Push(frozen).fault, SampleFault::kStuck);
}

TEST(MeasurementMonitor, BadQualityIsDetectedFirst) {
  for (const std::uint32_t q : {1u, 7u, 0xFFFFFFFFu}) {
    Stream s;
    s.PushSmooth();
    SampleIn x = Smooth(s.k + 1);
    x.quality = q;
    x.accel_mps2 = kNaN;  // would also be non-finite
    const SampleVerdict v = s.Push(x);
    EXPECT_FALSE(v.usable);
    EXPECT_EQ(v.fault, SampleFault::kBadQuality);
    EXPECT_TRUE(v.raised);
    EXPECT_EQ(s.monitor.count(SampleFault::kBadQuality), 1u);
  }
}

TEST(MeasurementMonitor, NonFiniteInAnyFieldIsDetected) {
  for (int field = 0; field < 4; ++field) {
    for (const double bad : {kNaN, kInf, -kInf}) {
      Stream s;
      s.PushSmooth();
      SampleIn x = Smooth(s.k + 1);
      (field == 0   ? x.disp_m
       : field == 1 ? x.vel_mps
       : field == 2 ? x.accel_mps2
                    : x.applied_force_n) = bad;
      const SampleVerdict v = s.Push(x);
      EXPECT_FALSE(v.usable);
      EXPECT_EQ(v.fault, SampleFault::kNonFinite) << "field " << field;
    }
  }
}

TEST(MeasurementMonitor, ValuesBeyondTheirLimitAreOutOfRange) {
  MonitorParams p;
  p.max_abs_force_n = 1000.0;
  struct Case {
    SampleIn at_limit, beyond;
  };
  const Case cases[] = {
      {{.accel_mps2 = 20.0}, {.accel_mps2 = -20.001}},
      {{.disp_m = -5.0}, {.disp_m = 5.001}},
      {{.vel_mps = 10.0}, {.vel_mps = -10.001}},
      {{.applied_force_n = -1000.0}, {.applied_force_n = 1000.001}},
  };
  for (const Case& c : cases) {
    MeasurementMonitor a(p);
    EXPECT_TRUE(a.Check(c.at_limit, kMs).usable);
    MeasurementMonitor b(p);
    const SampleVerdict v = b.Check(c.beyond, kMs);
    EXPECT_FALSE(v.usable);
    EXPECT_EQ(v.fault, SampleFault::kOutOfRange);
    EXPECT_EQ(b.count(SampleFault::kOutOfRange), 1u);
  }
}

TEST(MeasurementMonitor, OutOfRangeBeatsSpike) {
  Stream s;
  s.Push({.accel_mps2 = 0.0});
  EXPECT_EQ(s.Push({.accel_mps2 = 25.0}).fault, SampleFault::kOutOfRange);
}

TEST(MeasurementMonitor, RaisedMarksAChangeOfFaultKind) {
  Stream s;
  SampleIn bad_q = Smooth(0);
  bad_q.quality = 1;
  SampleIn nan = Smooth(0);
  nan.vel_mps = kNaN;
  const std::vector<std::pair<SampleIn, bool>> seq = {
      {Smooth(0), false}, {bad_q, true},      {bad_q, false}, {nan, true},
      {nan, false},       {Smooth(0), false}, {bad_q, true}};
  for (std::size_t i = 0; i < seq.size(); ++i) {
    SampleIn x = seq[i].first;
    if (x.quality == 0 && std::isfinite(x.vel_mps)) x = Smooth(s.k + 1);
    EXPECT_EQ(s.Push(x).raised, seq[i].second) << "sample " << i;
  }
}

// ---------------------------------------------------------------- gap and readmission

TEST(MeasurementMonitor, AShortGapIsRiddenThroughWithoutReadmission) {
  Stream s;
  for (int i = 0; i < 10; ++i) s.PushSmooth();  // last at 10 ms
  EXPECT_FALSE(s.monitor.CheckGap(15 * kMs - 1));
  EXPECT_TRUE(s.monitor.trusted(15 * kMs - 1));
  EXPECT_TRUE(s.monitor.CheckGap(15 * kMs));
  EXPECT_FALSE(s.monitor.CheckGap(15 * kMs));
  EXPECT_FALSE(s.monitor.CheckGap(16 * kMs));
  EXPECT_FALSE(s.monitor.CheckLost(59 * kMs));  // 49 ms of silence: held, not lost
  EXPECT_EQ(s.monitor.active(), SampleFault::kGap);
  EXPECT_FALSE(s.monitor.trusted(16 * kMs));
  EXPECT_EQ(s.monitor.count(SampleFault::kGap), 1u);
  EXPECT_EQ(s.monitor.last_fault_ns(), -1);

  // The stream resumes at 55 ms: trusted again at once.
  s.k = 54;
  EXPECT_TRUE(s.PushSmooth().usable);
  EXPECT_EQ(s.monitor.active(), SampleFault::kNone);
  EXPECT_TRUE(s.monitor.trusted(s.t));
  EXPECT_EQ(s.monitor.losses(), 0u);
  EXPECT_EQ(s.monitor.count(SampleFault::kGap), 1u);
}

TEST(MeasurementMonitor, AGapReachingTheHoldTimeIsALostStreamThatNeedsReadmission) {
  Stream s;
  for (int i = 0; i < 10; ++i) s.PushSmooth();  // last at 10 ms
  EXPECT_FALSE(s.monitor.CheckLost(60 * kMs - 1));
  EXPECT_FALSE(s.monitor.lost());
  EXPECT_TRUE(s.monitor.CheckLost(60 * kMs));
  EXPECT_FALSE(s.monitor.CheckLost(61 * kMs));  // once
  EXPECT_TRUE(s.monitor.lost());
  EXPECT_EQ(s.monitor.count(SampleFault::kGap), 1u);  // CheckLost detected the gap as well
  EXPECT_EQ(s.monitor.losses(), 1u);

  // The stream resumes at 100 ms: readmission counts from there.
  s.k = 99;
  EXPECT_TRUE(s.PushSmooth().usable);
  EXPECT_FALSE(s.monitor.lost());
  EXPECT_EQ(s.monitor.last_fault_ns(), 100 * kMs);
  while (s.t < 299 * kMs) {
    s.PushSmooth();
    ASSERT_FALSE(s.monitor.trusted(s.t)) << s.t;
  }
  s.PushSmooth();
  EXPECT_EQ(s.t, 300 * kMs);
  EXPECT_TRUE(s.monitor.trusted(s.t));
  EXPECT_EQ(s.monitor.losses(), 1u);
}

TEST(MeasurementMonitor, ASampleAfterALongSilenceCountsTheLossCheckLostMissed) {
  // The controller itself was stalled for 200 ms: it sees the silence only at the next sample.
  MeasurementMonitor m{MonitorParams{}};
  m.Check(Smooth(1), kMs);
  EXPECT_TRUE(m.Check(Smooth(201), 201 * kMs).usable);
  EXPECT_EQ(m.losses(), 1u);
  EXPECT_EQ(m.last_fault_ns(), 201 * kMs);
  EXPECT_FALSE(m.trusted(201 * kMs));
}

TEST(MeasurementMonitor, HoldBelowTheGapIsInvalid) {
  MonitorParams p;
  p.hold_ns = p.gap_ns - 1;
  EXPECT_NE(InvalidMessage(p).find("hold_ns = 4999999 must be >= gap_ns"), std::string::npos)
      << InvalidMessage(p);
}

TEST(MeasurementMonitor, NoGapBeforeTheFirstSample) {
  MeasurementMonitor m{MonitorParams{}};
  EXPECT_FALSE(m.CheckGap(1'000'000 * kMs));
  EXPECT_EQ(m.count(SampleFault::kGap), 0u);
}

TEST(MeasurementMonitor, LateSampleCountsTheGapCheckGapMissed) {
  MeasurementMonitor m{MonitorParams{}};
  m.Check(Smooth(1), kMs);
  const SampleVerdict v = m.Check(Smooth(7), 7 * kMs);
  EXPECT_TRUE(v.usable);  // the sample itself is fine
  EXPECT_EQ(m.count(SampleFault::kGap), 1u);
  EXPECT_EQ(m.last_fault_ns(), -1);  // shorter than the hold: ridden through
  EXPECT_TRUE(m.trusted(7 * kMs));
  // A sample just inside the gap time is no gap.
  MeasurementMonitor n{MonitorParams{}};
  n.Check(Smooth(1), kMs);
  n.Check(Smooth(2), 6 * kMs - 1);
  EXPECT_EQ(n.count(SampleFault::kGap), 0u);
}

TEST(MeasurementMonitor, TrustLapsesWithoutSamplesEvenWithoutCheckGap) {
  Stream s;
  s.PushSmooth();
  EXPECT_TRUE(s.monitor.trusted(s.t + 5 * kMs - 1));
  EXPECT_FALSE(s.monitor.trusted(s.t + 5 * kMs));
}

TEST(MeasurementMonitor, ReadmittedAfterReadmitTimeOfCleanSamplesNotBefore) {
  Stream s;
  for (int i = 0; i < 100; ++i) s.PushSmooth();
  SampleIn bad = Smooth(s.k + 1);
  bad.quality = 2;
  EXPECT_FALSE(s.Push(bad).usable);  // at 101 ms
  EXPECT_FALSE(s.monitor.trusted(s.t));
  while (s.t < 300 * kMs) {
    const SampleVerdict v = s.PushSmooth();
    ASSERT_TRUE(v.usable);  // usable, but the caller holds while not trusted
    ASSERT_EQ(s.monitor.active(), SampleFault::kNone);
    ASSERT_FALSE(s.monitor.trusted(s.t)) << s.t;
  }
  s.PushSmooth();  // 301 ms = 101 ms + 200 ms
  EXPECT_TRUE(s.monitor.trusted(s.t));
}

TEST(MeasurementMonitor, AFaultDuringReadmissionRestartsIt) {
  Stream s;
  SampleIn bad = Smooth(1);
  bad.quality = 1;
  s.Push(bad);  // 1 ms
  for (int i = 0; i < 99; ++i) s.PushSmooth();
  SampleIn nan = Smooth(s.k + 1);
  nan.disp_m = kNaN;
  s.Push(nan);  // 101 ms
  while (s.t < 300 * kMs) {
    s.PushSmooth();
    ASSERT_FALSE(s.monitor.trusted(s.t)) << s.t;
  }
  s.PushSmooth();
  EXPECT_TRUE(s.monitor.trusted(s.t));
  EXPECT_EQ(s.monitor.last_fault_ns(), 101 * kMs);
}

TEST(MeasurementMonitor, StuckStreamIsNotTrustedUntilReadmitted) {
  Stream s;
  const SampleIn frozen{.disp_m = 0.01};
  for (int i = 0; i < 60; ++i) s.Push(frozen);
  EXPECT_FALSE(s.monitor.trusted(s.t));
  const std::int64_t t_last_stuck = s.t;
  while (s.t < t_last_stuck + 200 * kMs) {
    s.PushSmooth();
    ASSERT_EQ(s.monitor.trusted(s.t), s.t >= t_last_stuck + 200 * kMs) << s.t;
  }
  EXPECT_TRUE(s.monitor.trusted(s.t));
}

TEST(MeasurementMonitor, ZeroReadmitTrustsTheNextCleanSample) {
  MonitorParams p;
  p.readmit_ns = 0;
  Stream s(p);
  SampleIn bad = Smooth(1);
  bad.quality = 1;
  s.Push(bad);
  EXPECT_FALSE(s.monitor.trusted(s.t));
  s.PushSmooth();
  EXPECT_TRUE(s.monitor.trusted(s.t));
}

TEST(MeasurementMonitor, CheckAndCheckGapDoNotAllocate) {
  MeasurementMonitor m{MonitorParams{}};
  std::vector<SampleIn> samples;
  for (std::uint64_t k = 1; k <= 10'000; ++k) {
    SampleIn x = Smooth(k);
    if (k % 97 == 0) x.accel_mps2 += 10.0;
    if (k % 101 == 0) x.quality = 1;
    samples.push_back(x);
  }
  const std::uint64_t before = ThreadHeapAllocations();
  std::uint64_t usable = 0;
  for (const SampleIn& x : samples) {
    const std::int64_t t = static_cast<std::int64_t>(x.k) * kMs;
    if (m.Check(x, t).usable) ++usable;
    m.CheckGap(t + kMs / 2);
    if (m.trusted(t)) ++usable;
  }
  EXPECT_EQ(ThreadHeapAllocations(), before);
  EXPECT_GT(usable, 0u);
}

}  // namespace
}  // namespace amdtdc::safety
