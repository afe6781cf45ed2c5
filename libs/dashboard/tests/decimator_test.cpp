// The decimator on simulated 1 kHz topics: explicit timestamps, no clock.
#include "amdtdc/dashboard/decimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "amdtdc/common/alloc_counter.hpp"
#include "amdtdc/common/error.hpp"

namespace amdtdc::dashboard {
namespace {

constexpr std::int64_t kPeriodNs = 1'000'000;  // 1 kHz
constexpr std::int64_t kSecondNs = 1'000'000'000;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

double Wave(int k) { return 0.3 * std::sin(0.05 * k); }

std::string ErrorOf(std::vector<std::string> names, std::int64_t interval_ns) {
  try {
    Decimator d(std::move(names), interval_ns);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Decimator, SingleSampleSpikeInWindowOf1000SurvivesAsMax) {
  Decimator d({"accel_mps2"}, kSecondNs);  // 1000 samples per window at 1 kHz
  constexpr int kSpike = 537;
  constexpr double kSpikeValue = 9.0;
  double lowest = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double v = k == kSpike ? kSpikeValue : Wave(k);
    if (k != kSpike) lowest = std::min(lowest, v);
    const double values[] = {v};
    ASSERT_FALSE(d.Add(k * kPeriodNs, values));
  }
  const double next[] = {0.0};
  ASSERT_TRUE(d.Add(1000 * kPeriodNs, next));
  const Window& w = d.window();
  EXPECT_EQ(w.count, 1000u);
  EXPECT_EQ(w.fields[0].max, kSpikeValue);
  EXPECT_EQ(w.fields[0].min, lowest);
  EXPECT_EQ(w.fields[0].last, Wave(999));
}

TEST(Decimator, NegativeSpikeAtDefaultRateSurvivesAsMinOfExactlyOneWindow) {
  Decimator d({"force_n", "stroke_m"});
  constexpr int kSpike = 4321;
  int windows_with_spike = 0;
  for (int k = 0; k < 10'000; ++k) {
    const double values[] = {k == kSpike ? -50.0 : Wave(k), 0.01 * Wave(k)};
    if (d.Add(k * kPeriodNs, values) && d.window().fields[0].min == -50.0) ++windows_with_spike;
  }
  if (d.Flush() && d.window().fields[0].min == -50.0) ++windows_with_spike;
  EXPECT_EQ(windows_with_spike, 1);
}

/// Emission trigger times of a run: the sample's timestamp for Add, now for Poll.
struct Emissions {
  std::vector<std::int64_t> triggers;
  std::uint64_t samples = 0;
};

void ExpectAtMost50PerSecond(const Emissions& e, std::int64_t run_ns) {
  for (std::int64_t s = 0; s * kSecondNs < run_ns; ++s) {
    int n = 0;
    for (std::int64_t t : e.triggers) n += t >= s * kSecondNs && t < (s + 1) * kSecondNs;
    EXPECT_LE(n, 50) << "second " << s;
  }
  for (std::size_t i = 1; i < e.triggers.size(); ++i) {
    EXPECT_GE(e.triggers[i] - e.triggers[i - 1], Decimator::kDefaultMinIntervalNs) << i;
  }
}

TEST(Decimator, AtMost50WindowsPerSimulatedSecondAt1kHz) {
  Decimator d({"accel_mps2"});
  Emissions e;
  constexpr int kSamples = 10'000;
  for (int k = 0; k < kSamples; ++k) {
    const double values[] = {Wave(k)};
    if (d.Add(k * kPeriodNs, values)) {
      e.triggers.push_back(k * kPeriodNs);
      e.samples += d.window().count;
    }
  }
  ExpectAtMost50PerSecond(e, kSamples * kPeriodNs);
  // A regular 1 kHz stream gives exactly 20 samples per 20 ms window.
  EXPECT_EQ(e.triggers.size(), 499u);
  ASSERT_TRUE(d.Flush());
  EXPECT_EQ(e.samples + d.window().count, static_cast<std::uint64_t>(kSamples));
}

TEST(Decimator, AtMost50WindowsPerSecondWithJitterAndPollsAheadOfTheSamples) {
  Decimator d({"accel_mps2"});
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::int64_t> jitter(0, 900'000);
  std::uniform_int_distribution<std::int64_t> poll_lead(0, 6'000'000);
  Emissions e;
  std::int64_t t = 0;
  std::int64_t now = 0;
  constexpr std::int64_t kRunNs = 20 * kSecondNs;
  for (int k = 0; t < kRunNs; ++k) {
    t = k * kPeriodNs + jitter(rng);  // non-decreasing: jitter < period
    const double values[] = {Wave(k)};
    if (d.Add(t, values)) {
      e.triggers.push_back(t);
      e.samples += d.window().count;
    }
    now = std::max(now, t + poll_lead(rng));
    if (d.Poll(now)) {
      e.triggers.push_back(now);
      e.samples += d.window().count;
    }
  }
  ExpectAtMost50PerSecond(e, kRunNs);
  EXPECT_GT(e.triggers.size(), 900u);  // still close to 50 per second
}

TEST(Decimator, WindowCarriesLastValueTimesAndCount) {
  Decimator d({"a", "b"});
  for (int k = 0; k < 20; ++k) {
    const double values[] = {static_cast<double>(k), -static_cast<double>(k)};
    ASSERT_FALSE(d.Add(1000 + k * kPeriodNs, values));
  }
  const double values[] = {100.0, 100.0};
  ASSERT_TRUE(d.Add(1000 + 20 * kPeriodNs, values));
  const Window& w = d.window();
  EXPECT_EQ(w.t_first_ns, 1000);
  EXPECT_EQ(w.t_last_ns, 1000 + 19 * kPeriodNs);
  EXPECT_EQ(w.count, 20u);
  EXPECT_EQ(w.fields[0].last, 19.0);
  EXPECT_EQ(w.fields[0].min, 0.0);
  EXPECT_EQ(w.fields[0].max, 19.0);
  EXPECT_EQ(w.fields[1].last, -19.0);
  EXPECT_EQ(w.fields[1].min, -19.0);
  EXPECT_EQ(w.fields[1].max, 0.0);
  EXPECT_EQ(d.pending_count(), 1u);  // the sample that closed it opened the next window
}

TEST(Decimator, NonFiniteValuesAreCountedAndExcludedFromMinMax) {
  Decimator d({"x", "y"});
  const double samples[][2] = {
      {1.0, kNaN}, {kNaN, kNaN}, {-2.0, kNaN}, {kInf, kNaN}, {kNaN, -kInf}};
  for (int k = 0; k < 5; ++k) ASSERT_FALSE(d.Add(k * kPeriodNs, samples[k]));
  ASSERT_TRUE(d.Flush());
  const Window& w = d.window();
  EXPECT_EQ(w.count, 5u);
  EXPECT_EQ(w.fields[0].nan_count, 3u);
  EXPECT_EQ(w.fields[0].min, -2.0);
  EXPECT_EQ(w.fields[0].max, 1.0);
  EXPECT_TRUE(std::isnan(w.fields[0].last));  // the last sample's value, as it was
  EXPECT_EQ(w.fields[1].nan_count, 5u);
  EXPECT_TRUE(std::isnan(w.fields[1].min));  // no finite value at all
  EXPECT_TRUE(std::isnan(w.fields[1].max));
  EXPECT_EQ(w.fields[1].last, -kInf);
}

TEST(Decimator, NanCountStartsAgainInEachWindow) {
  Decimator d({"x"});
  const double nan[] = {kNaN};
  const double one[] = {1.0};
  ASSERT_FALSE(d.Add(0, nan));
  ASSERT_TRUE(d.Add(20 * kPeriodNs, one));
  EXPECT_EQ(d.window().fields[0].nan_count, 1u);
  ASSERT_TRUE(d.Flush());
  EXPECT_EQ(d.window().fields[0].nan_count, 0u);
  EXPECT_EQ(d.window().fields[0].min, 1.0);
}

TEST(Decimator, FlushEmitsPartialWindowAndThenHasNothing) {
  Decimator d({"x"});
  EXPECT_FALSE(d.Flush());
  const double a[] = {3.0};
  const double b[] = {5.0};
  ASSERT_FALSE(d.Add(0, a));
  ASSERT_FALSE(d.Add(kPeriodNs, b));
  ASSERT_TRUE(d.Flush());
  EXPECT_EQ(d.window().count, 2u);
  EXPECT_EQ(d.window().fields[0].last, 5.0);
  EXPECT_EQ(d.pending_count(), 0u);
  EXPECT_FALSE(d.Flush());
  EXPECT_EQ(d.window().count, 2u);  // unchanged by an empty flush
  const double c[] = {7.0};
  ASSERT_FALSE(d.Add(2 * kPeriodNs, c));
  ASSERT_TRUE(d.Flush());
  EXPECT_EQ(d.window().count, 1u);
  EXPECT_EQ(d.window().t_first_ns, 2 * kPeriodNs);
}

TEST(Decimator, PollClosesTheLastWindowOfAQuietTopicOnceItsIntervalHasPassed) {
  Decimator d({"x"});
  const double v[] = {1.0};
  ASSERT_FALSE(d.Add(5 * kPeriodNs, v));
  ASSERT_FALSE(d.Add(6 * kPeriodNs, v));
  EXPECT_FALSE(d.Poll(24 * kPeriodNs));  // 19 ms after the window's first sample
  EXPECT_TRUE(d.Poll(25 * kPeriodNs));
  EXPECT_EQ(d.window().count, 2u);
  EXPECT_FALSE(d.Poll(100 * kPeriodNs));  // nothing pending
  // A late sample, older than that poll: its window may still not close before 20 ms after it.
  ASSERT_FALSE(d.Add(10 * kPeriodNs, v));
  ASSERT_FALSE(d.Add(44 * kPeriodNs, v));
  EXPECT_FALSE(d.Poll(44 * kPeriodNs));
  EXPECT_TRUE(d.Poll(45 * kPeriodNs));
  EXPECT_EQ(d.window().t_first_ns, 10 * kPeriodNs);
}

TEST(Decimator, ClockRestartClosesTheWindowAndStartsAfresh) {
  Decimator d({"x"});
  const double v[] = {1.0};
  ASSERT_FALSE(d.Add(100 * kSecondNs, v));
  ASSERT_FALSE(d.Add(100 * kSecondNs + kPeriodNs, v));
  const double w[] = {2.0};
  ASSERT_TRUE(d.Add(0, w));  // a replay started again from t = 0
  EXPECT_EQ(d.window().count, 2u);
  EXPECT_EQ(d.window().t_first_ns, 100 * kSecondNs);
  // The new epoch's window closes 20 ms into it, not 20 ms after the old epoch's times.
  for (int k = 1; k < 20; ++k) ASSERT_FALSE(d.Add(k * kPeriodNs, w));
  ASSERT_TRUE(d.Add(20 * kPeriodNs, w));
  EXPECT_EQ(d.window().t_first_ns, 0);
  EXPECT_EQ(d.window().count, 20u);
}

TEST(Decimator, SampleWithWrongFieldCountIsIgnoredAndCounted) {
  Decimator d({"x", "y"});
  const double one[] = {1.0};
  EXPECT_FALSE(d.Add(0, one));
  EXPECT_EQ(d.rejected_samples(), 1u);
  EXPECT_EQ(d.pending_count(), 0u);
}

TEST(Decimator, TimestampsNearTheEndOfInt64DoNotWrap) {
  Decimator d({"x"});
  const std::int64_t t = std::numeric_limits<std::int64_t>::max() - 5;
  const double v[] = {1.0};
  ASSERT_FALSE(d.Add(t, v));
  EXPECT_FALSE(d.Add(t + 1, v));
  EXPECT_FALSE(d.Poll(std::numeric_limits<std::int64_t>::max() - 1));
  EXPECT_TRUE(d.Poll(std::numeric_limits<std::int64_t>::max()));
}

TEST(Decimator, AddPollAndFlushDoNotAllocate) {
  Decimator d({"a", "b", "c"});
  std::uint64_t windows = 0;
  const std::uint64_t before = ThreadHeapAllocations();
  for (int k = 0; k < 10'000; ++k) {
    const double values[] = {Wave(k), k % 97 == 0 ? kNaN : 1.0, -Wave(k)};
    windows += d.Add(k * kPeriodNs, values);
    windows += d.Poll(k * kPeriodNs + 3 * kPeriodNs);
    if (k % 1000 == 999) windows += d.Flush();
  }
  EXPECT_EQ(ThreadHeapAllocations(), before);
  EXPECT_GT(windows, 400u);
}

TEST(Decimator, RejectsBadConfigurationNamingTheField) {
  EXPECT_EQ(ErrorOf({"x"}, 0),
            "dashboard decimator: min_interval_ns = 0 must be > 0 (20000000 gives at most 50 "
            "windows per second)");
  EXPECT_EQ(ErrorOf({}, kPeriodNs),
            "dashboard decimator: field_names is empty; give at least one field");
  EXPECT_EQ(ErrorOf({"x", ""}, kPeriodNs),
            "dashboard decimator: field_names[1] is empty; every field needs a name");
  EXPECT_EQ(ErrorOf({"x", "count"}, kPeriodNs),
            "dashboard decimator: field_names[1] = \"count\" is reserved for the window itself "
            "(t_first_ns, t_last_ns, count); rename the field");
  EXPECT_EQ(ErrorOf({"x", "y", "x"}, kPeriodNs),
            "dashboard decimator: field_names[2] = \"x\" repeats field_names[0]; field names "
            "must be unique");
}

}  // namespace
}  // namespace amdtdc::dashboard
