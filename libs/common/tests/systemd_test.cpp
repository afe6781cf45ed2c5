#include "amdtdc/common/systemd.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>

namespace amdtdc::systemd {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(Notifier, SaysReadyOnceWhenReady) {
  Notifier n(0);
  EXPECT_EQ(n.Tick(0, false, 0, ""), "");
  EXPECT_FALSE(n.ready_sent());
  EXPECT_EQ(n.Tick(100 * kMs, true, 100 * kMs, ""), "READY=1");
  EXPECT_TRUE(n.ready_sent());
  EXPECT_EQ(n.Tick(200 * kMs, true, 200 * kMs, ""), "");
}

TEST(Notifier, StatusWhenItChangesOnOneLine) {
  Notifier n(0);
  EXPECT_EQ(n.Tick(0, false, 0, "waiting for a writer of commands"),
            "STATUS=waiting for a writer of commands");
  EXPECT_EQ(n.Tick(100 * kMs, false, 0, "waiting for a writer of commands"), "");
  EXPECT_EQ(n.Tick(200 * kMs, true, 0, "running\nk=5"), "READY=1\nSTATUS=running k=5");
}

TEST(Notifier, FeedsEveryHalfIntervalWhileTheLoopGoesRound) {
  Notifier n(2000 * kMs);  // WatchdogSec=2
  int feeds = 0;
  for (std::int64_t t = 0; t <= 10'000 * kMs; t += 100 * kMs) {
    if (n.Tick(t, true, std::max<std::int64_t>(0, t - 5 * kMs), "").find("WATCHDOG=1") != std::string::npos) ++feeds;
  }
  EXPECT_EQ(feeds, 11);  // at 0, 1, 2, ... 10 s
  EXPECT_EQ(n.withheld(), 0u);
}

TEST(Notifier, AHungLoopStopsTheFeeding) {
  Notifier n(2000 * kMs);
  std::int64_t last_feed = -1;
  const std::int64_t hang_at = 3000 * kMs;
  for (std::int64_t t = 0; t <= 10'000 * kMs; t += 100 * kMs) {
    const std::int64_t alive = std::min(t, hang_at);  // the loop's last round
    if (n.Tick(t, true, alive, "").find("WATCHDOG=1") != std::string::npos) last_feed = t;
  }
  // The last feed came within half an interval of the hang, so systemd's 2 s run out by
  // 4 s after the hang at most; none came after.
  EXPECT_GE(last_feed, hang_at - 1000 * kMs);
  EXPECT_LE(last_feed, hang_at);
  EXPECT_GT(n.withheld(), 0u);
}

TEST(Notifier, ALoopThatNeverRanIsNotFed) {
  Notifier n(2000 * kMs);
  EXPECT_EQ(n.Tick(0, false, -1, ""), "");
  EXPECT_EQ(n.withheld(), 1u);
}

TEST(Notifier, FeedingResumesWhenTheLoopDoes) {
  Notifier n(2000 * kMs);
  EXPECT_EQ(n.Tick(0, true, 0, ""), "READY=1\nWATCHDOG=1");
  EXPECT_EQ(n.Tick(1500 * kMs, true, 0, ""), "");  // due, but the loop stopped at 0
  EXPECT_EQ(n.Tick(1600 * kMs, true, 1590 * kMs, ""), "WATCHDOG=1");
}

TEST(WatchdogInterval, ReadsMicrosecondsForThisPid) {
  EXPECT_EQ(WatchdogIntervalNs("2000000", nullptr, 42), 2000 * kMs);
  EXPECT_EQ(WatchdogIntervalNs("2000000", "", 42), 2000 * kMs);
  EXPECT_EQ(WatchdogIntervalNs("2000000", "42", 42), 2000 * kMs);
  EXPECT_EQ(WatchdogIntervalNs("2000000", "43", 42), 0);  // meant for another process
  EXPECT_EQ(WatchdogIntervalNs(nullptr, nullptr, 42), 0);
  EXPECT_EQ(WatchdogIntervalNs("0", nullptr, 42), 0);
  EXPECT_EQ(WatchdogIntervalNs("2s", nullptr, 42), 0);
  EXPECT_EQ(WatchdogIntervalNs("-5", nullptr, 42), 0);
  EXPECT_EQ(WatchdogIntervalNs("2000000", "x", 42), 0);
}

/// A datagram socket bound like systemd's, to receive what a service sends.
class Listener {
 public:
  explicit Listener(const std::string& address) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un un{};
    un.sun_family = AF_UNIX;
    std::memcpy(un.sun_path, address.data(), address.size());
    socklen_t len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + address.size());
    if (address[0] == '@') {
      un.sun_path[0] = '\0';
    } else {
      ++len;
    }
    ok_ = ::bind(fd_, reinterpret_cast<sockaddr*>(&un), len) == 0;
    timeval tv{2, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~Listener() { ::close(fd_); }
  bool ok() const { return ok_; }
  std::string Receive() {
    char buf[512];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  }

 private:
  int fd_ = -1;
  bool ok_ = false;
};

TEST(NotifySocket, SendsToAPathSocket) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("amdtdc-notify-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "notify").string();
  Listener systemd(path);
  ASSERT_TRUE(systemd.ok());
  const NotifySocket s(path);
  EXPECT_TRUE(s.Send("READY=1\nSTATUS=matched"));
  EXPECT_EQ(systemd.Receive(), "READY=1\nSTATUS=matched");
  std::filesystem::remove_all(dir);
}

TEST(NotifySocket, SendsToAnAbstractSocket) {
  const std::string name = "@amdtdc-notify-test-" + std::to_string(::getpid());
  Listener systemd(name);
  ASSERT_TRUE(systemd.ok());
  const NotifySocket s(name);
  EXPECT_TRUE(s.Send("WATCHDOG=1"));
  EXPECT_EQ(systemd.Receive(), "WATCHDOG=1");
}

TEST(NotifySocket, NobodyListeningIsNotSent) {
  const NotifySocket s("@amdtdc-notify-nobody-" + std::to_string(::getpid()));
  EXPECT_FALSE(s.Send("READY=1"));
}

TEST(NotifySocket, RejectsAddressesThatAreNoSockets) {
  EXPECT_THROW(NotifySocket(""), std::runtime_error);
  EXPECT_THROW(NotifySocket("relative/notify"), std::runtime_error);
  EXPECT_THROW(NotifySocket("/" + std::string(200, 'x')), std::runtime_error);
}

TEST(NotifySocket, FromEnvironment) {
  ::unsetenv("NOTIFY_SOCKET");
  EXPECT_FALSE(NotifySocket::FromEnvironment().has_value());
  ::setenv("NOTIFY_SOCKET", "@amdtdc-env", 1);
  const auto s = NotifySocket::FromEnvironment();
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->address(), "@amdtdc-env");
  ::unsetenv("NOTIFY_SOCKET");
}

}  // namespace
}  // namespace amdtdc::systemd
