#include "amdtdc/sim/command_ledger.hpp"

#include <gtest/gtest.h>

namespace amdtdc::sim {
namespace {

constexpr std::int64_t kMs = 1'000'000;
using A = CommandLedger::Arrival;

TEST(CommandLedger, OnTimeAndLateCommandsAreTimedFromTheirOwnSample) {
  CommandLedger l(8);
  l.Publish(0, 0);
  const auto a = l.OnCommand(0, 0, true, true, true, 400'000);
  EXPECT_EQ(a.arrival, A::kOnTime);
  EXPECT_DOUBLE_EQ(a.latency_us, 400.0);
  l.Publish(1, kMs);
  l.Publish(2, 2 * kMs);
  const auto b = l.OnCommand(1, 2, true, true, true, 2 * kMs + 100'000);
  EXPECT_EQ(b.arrival, A::kLate);
  EXPECT_DOUBLE_EQ(b.latency_us, 1100.0);
  EXPECT_EQ(l.late(), 1u);
  EXPECT_EQ(l.on_time(), 1u);
}

TEST(CommandLedger, AnIgnoredStandbyCommandDoesNotAnswerTheSampleItsOwnerStillAnswers) {
  // The hot standby's command for sample 5 comes first and is ignored while the primary owns
  // the actuator; the primary's for 5 then comes, is applied, and must count on time.
  CommandLedger l(8);
  for (std::uint64_t k = 0; k <= 5; ++k) l.Publish(k, static_cast<std::int64_t>(k) * kMs);
  for (std::uint64_t k = 0; k < 5; ++k) l.OnCommand(k, k, true, true, true, 0);
  EXPECT_EQ(l.OnCommand(5, 5, true, false, true, 5 * kMs + 200'000).arrival, A::kIgnored);
  EXPECT_FALSE(l.answered(5));
  const auto p = l.OnCommand(5, 5, true, true, true, 5 * kMs + 300'000);
  EXPECT_EQ(p.arrival, A::kOnTime);
  EXPECT_DOUBLE_EQ(p.latency_us, 300.0);
  EXPECT_TRUE(l.answered(5));
  EXPECT_EQ(l.on_time(), 6u);
}

TEST(CommandLedger, ValidCommandsWhileNotEngagedAnswerWithoutTiming) {
  CommandLedger l(8);
  l.Publish(0, 0);
  const auto r = l.OnCommand(0, 0, true, false, false, 10);
  EXPECT_EQ(r.arrival, A::kAnswered);
  EXPECT_LT(r.latency_us, 0.0);
  EXPECT_TRUE(l.answered(0));
  EXPECT_EQ(l.on_time(), 0u);
}

TEST(CommandLedger, RejectedRepeatedFutureAndOutOfWindowCommandsAreIgnored) {
  CommandLedger l(4);
  for (std::uint64_t k = 0; k < 10; ++k) l.Publish(k, 0);
  EXPECT_EQ(l.OnCommand(9, 9, false, false, true, 0).arrival, A::kIgnored);  // rejected
  EXPECT_EQ(l.OnCommand(10, 9, true, true, true, 0).arrival, A::kIgnored);   // future
  EXPECT_EQ(l.OnCommand(5, 9, true, true, true, 0).arrival, A::kIgnored);    // out of window
  EXPECT_EQ(l.OnCommand(9, 9, true, true, true, 0).arrival, A::kOnTime);
  EXPECT_EQ(l.OnCommand(9, 9, true, true, true, 0).arrival, A::kIgnored);    // again
}

TEST(CommandLedger, UnansweredSamplesAreLostWhenTheyLeaveTheWindowOrTheRunEnds) {
  CommandLedger l(4);
  for (std::uint64_t k = 0; k < 10; ++k) {
    l.Publish(k, 0);
    if (k % 3 != 0) l.OnCommand(k, k, true, true, true, 0);  // 0, 3, 6, 9 never answered
  }
  EXPECT_EQ(l.lost(), 2u);  // 0 and 3 have left the window
  l.Finish(10);
  EXPECT_EQ(l.lost(), 4u);
}

}  // namespace
}  // namespace amdtdc::sim
