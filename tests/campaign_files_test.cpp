// amdtdc fault-campaign's own files: written under temporary names, renamed when complete.
#include <gtest/gtest.h>
#include <sys/inotify.h>
#include <unistd.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "test_util.hpp"

namespace {

using namespace amdtdc::testing;

/// The (mask, name) events queued on an inotify descriptor, read without blocking.
std::vector<std::pair<std::uint32_t, std::string>> Drain(int fd) {
  std::vector<std::pair<std::uint32_t, std::string>> events;
  alignas(inotify_event) char buf[64 * 1024];
  while (true) {
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) break;
    for (ssize_t at = 0; at < n;) {
      const auto* e = reinterpret_cast<const inotify_event*>(buf + at);
      events.emplace_back(e->mask, e->len > 0 ? std::string(e->name) : std::string());
      at += static_cast<ssize_t>(sizeof(inotify_event) + e->len);
    }
  }
  return events;
}

bool Saw(const std::vector<std::pair<std::uint32_t, std::string>>& events, std::uint32_t mask,
         const std::string& name) {
  for (const auto& [m, n] : events) {
    if ((m & mask) != 0 && n == name) return true;
  }
  return false;
}

// Whether the row passes does not matter here (without the services built it fails at once);
// only how campaign.md and campaign.csv come to be.
TEST(FaultCampaign, WritesItsTablesUnderTemporaryNamesAndRenamesThemWhenComplete) {
  const fs::path out = TempDir("campaign-files");
  fs::create_directories(out);
  const int fd = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  ASSERT_GE(fd, 0);
  ASSERT_GE(inotify_add_watch(fd, out.c_str(), IN_CREATE | IN_MOVED_FROM | IN_MOVED_TO), 0);

  const Result r = RunBin("amdtdc", "fault-campaign --config " + kPreset.string() +
                                        " --only command-corrupt --at 0.5 --after 0.5 --domain " +
                                        std::to_string(UniqueDomain(41)) + " --out " +
                                        out.string());
  const auto events = Drain(fd);
  close(fd);
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;

  for (const std::string name : {"campaign.md", "campaign.csv"}) {
    EXPECT_FALSE(Saw(events, IN_CREATE, name)) << name << " was written in place";
    EXPECT_TRUE(Saw(events, IN_CREATE, name + ".tmp")) << name;
    EXPECT_TRUE(Saw(events, IN_MOVED_FROM, name + ".tmp")) << name;
    EXPECT_TRUE(Saw(events, IN_MOVED_TO, name)) << name;
    EXPECT_TRUE(fs::exists(out / name)) << name;
    EXPECT_FALSE(fs::exists(out / (name + ".tmp"))) << name;
  }
  const std::string csv = ReadAll(out / "campaign.csv");
  EXPECT_EQ(csv.rfind("fault,spec,detection_latency_ms,", 0), 0u) << csv;
  EXPECT_NE(csv.find("\ncommand-corrupt,command:corrupt@0.5,"), std::string::npos) << csv;
  EXPECT_NE(ReadAll(out / "campaign.md").find("\nBounds: docs/safety.md."), std::string::npos);
}

}  // namespace
