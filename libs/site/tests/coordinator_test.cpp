#include "amdtdc/site/coordinator.hpp"

#include <gtest/gtest.h>

namespace amdtdc::site {
namespace {

using Phase = Coordinator::Phase;
using Kind = Coordinator::Action::Kind;
constexpr std::int64_t kS = 1'000'000'000;

Coordinator Make(bool arm = true) {
  Coordinator::Options o;
  o.services = {"plant", "wind", "sensor", "controller", "supervisor"};
  o.arm = arm;
  return Coordinator(o);
}

void AllAre(Coordinator& c, Phase p, std::int64_t now, std::uint32_t pid_base = 100) {
  std::uint32_t pid = pid_base;
  for (const char* s : {"plant", "wind", "sensor", "controller", "supervisor"}) {
    c.OnHeartbeat(s, pid++, p, now);
  }
}

int Starts(const std::vector<Coordinator::Action>& a, const std::string& target) {
  int n = 0;
  for (const auto& x : a) n += x.kind == Kind::kStart && x.target == target;
  return n;
}

TEST(Coordinator, StartsAndArmsOnceEveryServiceIsReady) {
  Coordinator c = Make();
  AllAre(c, Phase::kWaiting, 0);
  c.OnHeartbeat("plant", 100, Phase::kStarting, 0);
  auto a = c.Tick(0);
  ASSERT_EQ(a.size(), 1u);  // only the report
  EXPECT_EQ(a[0].kind, Kind::kReport);
  EXPECT_EQ(a[0].text, "waiting for plant (starting: not matched with its peers yet)");
  EXPECT_FALSE(c.started());
  c.OnHeartbeat("plant", 100, Phase::kWaiting, kS);
  a = c.Tick(kS);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(Starts(a, "*"), 1);
  EXPECT_EQ(a[1].kind, Kind::kArm);
  EXPECT_EQ(a[1].target, "supervisor");
  EXPECT_TRUE(c.started());
  EXPECT_TRUE(c.Tick(kS + 1).empty());
}

TEST(Coordinator, NoArmWhenToldNot) {
  Coordinator c = Make(false);
  AllAre(c, Phase::kWaiting, 0);
  const auto a = c.Tick(0);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(Starts(a, "*"), 1);
}

TEST(Coordinator, NamesServicesNeverHeardAndReportsEveryTenSeconds) {
  Coordinator c = Make();
  c.OnHeartbeat("plant", 1, Phase::kWaiting, 0);
  c.OnHeartbeat("unknown-service", 2, Phase::kWaiting, 0);  // ignored
  EXPECT_EQ(c.Missing(0),
            "wind (no heartbeat), sensor (no heartbeat), controller (no heartbeat), supervisor "
            "(no heartbeat)");
  int reports = 0;
  for (std::int64_t t = 0; t < 30 * kS; t += kS / 10) {
    c.OnHeartbeat("plant", 1, Phase::kWaiting, t);
    reports += static_cast<int>(c.Tick(t).size());
  }
  EXPECT_EQ(reports, 3);  // at 0, 10 and 20 s
}

TEST(Coordinator, AServiceSilentTooLongIsNotReady) {
  Coordinator c = Make();
  AllAre(c, Phase::kWaiting, 0);
  c.OnHeartbeat("plant", 100, Phase::kWaiting, 0);
  AllAre(c, Phase::kWaiting, 5 * kS);
  c.OnHeartbeat("plant", 100, Phase::kWaiting, 0);  // plant's last heartbeat stays at 0
  EXPECT_EQ(c.Missing(5 * kS), "plant (silent for 5 s)");
}

TEST(Coordinator, StartsARestartedServiceAgain) {
  Coordinator c = Make();
  AllAre(c, Phase::kWaiting, 0);
  c.Tick(0);
  std::int64_t t = kS;
  AllAre(c, Phase::kRunning, t);
  EXPECT_TRUE(c.Tick(t).empty());
  // systemd restarted the controller: a new pid, matched, waiting for START.
  t = 10 * kS;
  AllAre(c, Phase::kRunning, t);
  c.OnHeartbeat("controller", 999, Phase::kWaiting, t);
  auto a = c.Tick(t);
  ASSERT_EQ(Starts(a, "controller"), 1);
  EXPECT_EQ(c.restarts_started(), 1u);
  // Not again at once; again after resend_ns while it still waits.
  EXPECT_EQ(Starts(c.Tick(t + kS), "controller"), 0);
  c.OnHeartbeat("controller", 999, Phase::kWaiting, t + 2 * kS);
  EXPECT_EQ(Starts(c.Tick(t + 2 * kS), "controller"), 1);
  c.OnHeartbeat("controller", 999, Phase::kRunning, t + 3 * kS);
  AllAre(c, Phase::kRunning, t + 3 * kS);
  c.OnHeartbeat("controller", 999, Phase::kRunning, t + 3 * kS);
  EXPECT_TRUE(c.Tick(t + 5 * kS).empty());
}

TEST(Coordinator, ANewProcessGetsItsStartAtOnce) {
  Coordinator c = Make();
  AllAre(c, Phase::kWaiting, 0);
  c.Tick(0);
  // Within resend_ns of the site's START, a service restarts: its new pid clears the wait.
  AllAre(c, Phase::kRunning, kS / 2);
  c.OnHeartbeat("sensor", 777, Phase::kWaiting, kS);
  EXPECT_EQ(Starts(c.Tick(kS), "sensor"), 1);
}

TEST(Coordinator, ReportsAServiceFallingSilentAndComingBack) {
  Coordinator c = Make();
  AllAre(c, Phase::kWaiting, 0);
  c.Tick(0);
  for (const char* s : {"wind", "sensor", "controller", "supervisor"}) {
    c.OnHeartbeat(s, 1, Phase::kRunning, 4 * kS);
  }
  auto a = c.Tick(4 * kS);  // plant last heard at 0
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].target, "plant");
  EXPECT_NE(a[0].text.find("fell silent"), std::string::npos);
  EXPECT_TRUE(c.Tick(4 * kS + 1).empty());  // once
  c.OnHeartbeat("plant", 555, Phase::kStarting, 5 * kS);
  a = c.Tick(5 * kS);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_NE(a[0].text.find("heard again (pid 555)"), std::string::npos);
  // It is sent START only once it is matched and waiting.
  c.OnHeartbeat("plant", 555, Phase::kWaiting, 6 * kS);
  EXPECT_EQ(Starts(c.Tick(6 * kS), "plant"), 1);
}

TEST(Coordinator, NeedsServices) {
  EXPECT_THROW(Coordinator(Coordinator::Options{}), std::invalid_argument);
}

}  // namespace
}  // namespace amdtdc::site
