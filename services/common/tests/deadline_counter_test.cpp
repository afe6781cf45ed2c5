// DeadlineCounter from synthetic arrival times: what a reader of a 1 kHz stream reports.
#include <gtest/gtest.h>

#include "amdtdc/service/service.hpp"

namespace amdtdc::service {
namespace {

constexpr std::int64_t kPeriod = 1'000'000;

TEST(DeadlineCounter, JitterWithinHalfAPeriodCountsNothing) {
  DeadlineCounter c(kPeriod);
  std::int64_t t = 0;
  for (int k = 0; k < 1000; ++k) c.OnSample(t += (k % 2 ? kPeriod + 400'000 : kPeriod - 400'000));
  EXPECT_EQ(c.closed(), 0u);
  EXPECT_EQ(c.worst(), 0u);
}

TEST(DeadlineCounter, WriterPausedFor100msCounts100Misses) {
  DeadlineCounter c(kPeriod);
  std::int64_t t = 0;
  for (int k = 0; k < 10; ++k) c.OnSample(t += kPeriod);
  c.OnSample(t += 101 * kPeriod);  // samples k and k+1 are 101 periods apart: 100 missing
  EXPECT_EQ(c.closed(), 100u);
  EXPECT_EQ(c.worst(), 100u);
  c.OnSample(t += 3 * kPeriod);
  EXPECT_EQ(c.closed(), 102u);
  EXPECT_EQ(c.worst(), 100u);
}

TEST(DeadlineCounter, OpenGapIsPendingUntilTheNextSample) {
  DeadlineCounter c(kPeriod);
  EXPECT_EQ(c.Total(5 * kPeriod), 0u) << "nothing is missed before the first sample";
  c.OnSample(0);
  EXPECT_EQ(c.Pending(10 * kPeriod), 9u);
  EXPECT_EQ(c.Total(10 * kPeriod), 9u);
  EXPECT_EQ(c.closed(), 0u);
}

}  // namespace
}  // namespace amdtdc::service
