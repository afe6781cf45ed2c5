#include "amdtdc/loop/controller_core.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "amdtdc/common/alloc_counter.hpp"

namespace amdtdc::loop {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr double kBhat = 2.5e-4;  // 1/kg: the preset's b̂ (b̂/b = 5 at 20 t)

control::TdcParams Tdc(control::TdeMode tde = control::TdeMode::kAligned) {
  control::TdcParams p;
  p.bhat_per_kg = kBhat;
  p.tde = tde;
  return p;
}

/// A smooth top-floor signal: what a building at 0.52 Hz reads, sample k at k ms.
safety::SampleIn Sample(std::uint64_t k, double applied_force_n = 1000.0) {
  const double t = static_cast<double>(k) * 1e-3;
  const double w = 2.0 * M_PI * 0.52;
  return {k, 0.01 * std::sin(w * t), 0.01 * w * std::cos(w * t),
          -0.01 * w * w * std::sin(w * t), applied_force_n, 0};
}

/// Eq. 17 by hand for the aligned form: f = f_applied + (1/b̂)(−ẍ − ω_m² x − 2 ξ_m ω_m ẋ).
double Law(const safety::SampleIn& s) {
  const double wm = 2.0 * M_PI * 0.1;
  return s.applied_force_n + (-s.accel_mps2 - wm * wm * s.disp_m - 2.0 * wm * s.vel_mps) / kBhat;
}

struct Driver {
  ControllerCore core{Tdc(), safety::MonitorParams{}};
  CommandOut Step(std::int64_t t, const safety::SampleIn& s) {
    core.Judge(s, t);
    return core.Answer(t);
  }
  CommandOut Step(std::uint64_t k) { return Step(static_cast<std::int64_t>(k) * kMs, Sample(k)); }
};

TEST(ControllerCore, AnswersTheTdcLawOnACleanStream) {
  Driver r;
  for (std::uint64_t k = 1; k <= 100; ++k) {
    const CommandOut c = r.Step(k);
    EXPECT_EQ(c.k, k);
    EXPECT_EQ(c.mode, 0);
    EXPECT_NEAR(c.force_n, Law(Sample(k)), 1e-9 * std::abs(Law(Sample(k))) + 1e-9);
  }
  EXPECT_EQ(r.core.holds(), 0u);
}

TEST(ControllerCore, AFaultySampleHoldsTheLastCommandAndTheStreamIsReadmittedOnlyAfterReadmit) {
  // The defect this class fixes: the law resumed at the next clean sample, although a stream
  // is trusted again only after readmit_s (0.2 s) of clean samples.
  Driver r;
  for (std::uint64_t k = 1; k <= 100; ++k) r.Step(k);
  const double last = r.Step(100).force_n;
  safety::SampleIn bad = Sample(101);
  bad.accel_mps2 = std::nan("");
  const CommandOut held = r.Step(101 * kMs, bad);
  EXPECT_EQ(held.mode, 1);
  EXPECT_EQ(held.force_n, last);
  for (std::uint64_t k = 102; k < 301; ++k) {
    const CommandOut c = r.Step(k);
    ASSERT_EQ(c.mode, 1) << "k = " << k;  // not trusted yet: hold the force acting
    ASSERT_EQ(c.force_n, Sample(k).applied_force_n) << "k = " << k;
  }
  const CommandOut back = r.Step(301);  // 200 ms after the faulty sample
  EXPECT_EQ(back.mode, 0);
  EXPECT_NEAR(back.force_n, Law(Sample(301)), 1e-6);
}

TEST(ControllerCore, AShortGapIsRiddenThroughAndReportedAsAGap) {
  Driver r;
  for (std::uint64_t k = 1; k <= 50; ++k) r.Step(k);
  EXPECT_EQ(r.core.OnSilence(54 * kMs), std::nullopt);
  EXPECT_EQ(r.core.OnSilence(55 * kMs), safety::Alarm::kMeasurementGap);  // 5 ms after 50
  EXPECT_EQ(r.core.OnSilence(79 * kMs), safety::Alarm::kMeasurementGap);  // still a gap
  const CommandOut c = r.Step(80);  // 30 ms of silence: back to the law at once
  EXPECT_EQ(c.mode, 0);
  EXPECT_NEAR(c.force_n, Law(Sample(80)), 1e-6);
  EXPECT_EQ(r.core.OnSilence(81 * kMs), std::nullopt);
}

TEST(ControllerCore, ALostStreamIsReportedAtTheHoldTimeAndReadmittedAfterReadmit) {
  Driver r;
  for (std::uint64_t k = 1; k <= 50; ++k) r.Step(k);
  EXPECT_EQ(r.core.OnSilence(99 * kMs), safety::Alarm::kMeasurementGap);
  EXPECT_EQ(r.core.OnSilence(100 * kMs), safety::Alarm::kMeasurementLost);  // 50 ms after 50
  EXPECT_EQ(r.core.OnSilence(600 * kMs), safety::Alarm::kMeasurementLost);
  for (std::uint64_t k = 601; k < 801; ++k) ASSERT_EQ(r.Step(k).mode, 1) << "k = " << k;
  EXPECT_EQ(r.Step(801).mode, 0);
}

TEST(ControllerCore, AfterAStallOnlyTheNewestSampleIsAnswered) {
  Driver r;
  for (std::uint64_t k = 1; k <= 10; ++k) r.Step(k);
  // The process was stalled for 30 ms: 30 samples wait, all arriving now.
  for (std::uint64_t k = 11; k <= 40; ++k) r.core.Judge(Sample(k), 40 * kMs);
  const CommandOut c = r.core.Answer(40 * kMs);
  EXPECT_EQ(c.k, 40u);
  EXPECT_EQ(c.mode, 0);  // a 30 ms silence is ridden through
  EXPECT_EQ(r.core.skipped(), 29u);
}

TEST(ControllerCore, ThePaperFormTakesUpFromTheForceActingAfterALoss) {
  ControllerCore core(Tdc(control::TdeMode::kPaper), safety::MonitorParams{});
  for (std::uint64_t k = 1; k <= 10; ++k) {
    core.Judge(Sample(k, 0.0), static_cast<std::int64_t>(k) * kMs);
    core.Answer(static_cast<std::int64_t>(k) * kMs);
  }
  core.OnSilence(100 * kMs);  // lost
  std::uint64_t k = 101;
  for (; k < 301; ++k) {
    core.Judge(Sample(k, 5000.0), static_cast<std::int64_t>(k) * kMs);
    core.Answer(static_cast<std::int64_t>(k) * kMs);
  }
  core.Judge(Sample(k, 5000.0), static_cast<std::int64_t>(k) * kMs);
  const CommandOut c = core.Answer(static_cast<std::int64_t>(k) * kMs);
  EXPECT_EQ(c.mode, 0);
  // f(t−Δt) is the remembered command, taken up from the 5 kN acting: as the aligned law.
  EXPECT_NEAR(c.force_n, Law(Sample(k, 5000.0)), 1e-6);
}

TEST(ControllerCore, JudgeAnswerAndSilenceDoNotAllocate) {
  Driver r;
  r.Step(1);
  const std::uint64_t before = ThreadHeapAllocations();
  std::int64_t t = kMs;
  for (std::uint64_t k = 2; k < 5000; ++k) {
    t += kMs;
    if (k % 500 == 0) {  // a lost stream now and then
      t += 60 * kMs;
      r.core.OnSilence(t);
    }
    r.Step(t, Sample(k));
  }
  EXPECT_EQ(ThreadHeapAllocations(), before);
  EXPECT_GT(r.core.holds(), 0u);
}

}  // namespace
}  // namespace amdtdc::loop
