#include "amdtdc/safety/modes.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace amdtdc::safety {
namespace {

TEST(ModeName, NamesEveryMode) {
  EXPECT_STREQ(ModeName(Mode::kStandby), "STANDBY");
  EXPECT_STREQ(ModeName(Mode::kActive), "ACTIVE");
  EXPECT_STREQ(ModeName(Mode::kDegraded), "DEGRADED");
  EXPECT_STREQ(ModeName(Mode::kSafe), "SAFE");
  EXPECT_STREQ(ModeName(static_cast<Mode>(9)), "UNKNOWN");
}

TEST(ModeName, EnumValuesAreStable) {
  EXPECT_EQ(static_cast<int>(Mode::kStandby), 0);
  EXPECT_EQ(static_cast<int>(Mode::kActive), 1);
  EXPECT_EQ(static_cast<int>(Mode::kDegraded), 2);
  EXPECT_EQ(static_cast<int>(Mode::kSafe), 3);
}

TEST(ParseMode, RoundTripsEveryName) {
  for (const Mode m : {Mode::kStandby, Mode::kActive, Mode::kDegraded, Mode::kSafe}) {
    Mode out = m == Mode::kSafe ? Mode::kStandby : Mode::kSafe;
    ASSERT_TRUE(ParseMode(ModeName(m), out)) << ModeName(m);
    EXPECT_EQ(out, m);
  }
}

TEST(ParseMode, IsCaseInsensitive) {
  Mode out = Mode::kStandby;
  EXPECT_TRUE(ParseMode("active", out));
  EXPECT_EQ(out, Mode::kActive);
  EXPECT_TRUE(ParseMode("DeGrAdEd", out));
  EXPECT_EQ(out, Mode::kDegraded);
  EXPECT_TRUE(ParseMode("safe", out));
  EXPECT_EQ(out, Mode::kSafe);
  EXPECT_TRUE(ParseMode("Standby", out));
  EXPECT_EQ(out, Mode::kStandby);
}

TEST(ParseMode, RejectsOtherTextAndLeavesOutputUnchanged) {
  const std::vector<std::string> others = {
      "", "ACTIV", "ACTIVEE", " ACTIVE", "SAFE\n", "UNKNOWN", "1", std::string("SAFE\0", 5)};
  for (const std::string& s : others) {
    Mode out = Mode::kDegraded;
    EXPECT_FALSE(ParseMode(s, out)) << '"' << s << '"';
    EXPECT_EQ(out, Mode::kDegraded);
  }
}

}  // namespace
}  // namespace amdtdc::safety
