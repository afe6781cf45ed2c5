#include "amdtdc/safety/alarms.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace amdtdc::safety {
namespace {

TEST(Alarms, EveryAlarmHasAUniqueNameThatParsesBack) {
  std::set<std::string> names;
  for (int i = 0; i < static_cast<int>(Alarm::kCount); ++i) {
    const auto a = static_cast<Alarm>(i);
    const std::string name = AlarmName(a);
    EXPECT_NE(name, "unknown") << i;
    EXPECT_TRUE(names.insert(name).second) << name << " twice";
    ASSERT_TRUE(ParseAlarm(name).has_value()) << name;
    EXPECT_EQ(*ParseAlarm(name), a);
  }
}

TEST(Alarms, AMistypedCodeIsNoAlarmRatherThanSilentlyInfo) {
  EXPECT_FALSE(ParseAlarm("command_timout").has_value());
  EXPECT_FALSE(ParseAlarm("").has_value());
  EXPECT_FALSE(ParseAlarm("measurement_").has_value());  // a prefix is no code
  EXPECT_STREQ(AlarmName(Alarm::kCount), "unknown");
}

TEST(Alarms, SeveritiesFollowTheTiers) {
  // Gaps hold (degrade, not directed); losses go SAFE; divergence and the operator latch.
  EXPECT_EQ(SeverityOf(Alarm::kCommandGap), Severity::kDegrade);
  EXPECT_FALSE(Info(Alarm::kCommandGap).directs);
  EXPECT_EQ(SeverityOf(Alarm::kMeasurementGap), Severity::kDegrade);
  EXPECT_FALSE(Info(Alarm::kMeasurementGap).directs);
  EXPECT_EQ(SeverityOf(Alarm::kCommandTimeout), Severity::kDegrade);
  EXPECT_EQ(SeverityOf(Alarm::kMeasurementLost), Severity::kSafe);
  EXPECT_EQ(SeverityOf(Alarm::kMeasurementStuck), Severity::kSafe);
  EXPECT_EQ(SeverityOf(Alarm::kControllerLost), Severity::kSafe);
  EXPECT_EQ(SeverityOf(Alarm::kPrimaryControllerLost), Severity::kDegrade);
  EXPECT_EQ(SeverityOf(Alarm::kActuatorSafe), Severity::kSafe);
  EXPECT_EQ(SeverityOf(Alarm::kDivergence), Severity::kLatch);
  EXPECT_EQ(SeverityOf(Alarm::kOperatorSafe), Severity::kLatch);
  EXPECT_EQ(SeverityOf(Alarm::kMeasurementSpike), Severity::kDegrade);
  EXPECT_TRUE(Info(Alarm::kMeasurementSpike).directs);
}

TEST(Alarms, RejectionsAndSampleFaultsMapToTheirAlarms) {
  EXPECT_EQ(AlarmOf(Reject::kNonFinite), Alarm::kCommandNonFinite);
  EXPECT_EQ(AlarmOf(Reject::kDuplicate), Alarm::kCommandDuplicate);
  EXPECT_FALSE(AlarmOf(Reject::kNone).has_value());
  EXPECT_EQ(AlarmOf(SampleFault::kSpike), Alarm::kMeasurementSpike);
  EXPECT_EQ(AlarmOf(SampleFault::kGap), Alarm::kMeasurementGap);
  EXPECT_FALSE(AlarmOf(SampleFault::kNone).has_value());
  for (int r = 1; r < static_cast<int>(Reject::kCount); ++r) {
    const auto a = AlarmOf(static_cast<Reject>(r));
    ASSERT_TRUE(a.has_value());
    EXPECT_EQ(std::string(AlarmName(*a)), std::string("command_") + RejectName(static_cast<Reject>(r)));
  }
}

}  // namespace
}  // namespace amdtdc::safety
