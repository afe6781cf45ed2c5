// ProcessGroup, the launcher's children, on small system programs from /bin.
#include "launch.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <new>

namespace {

// A forked child that allocates before exec exits with this code instead of running the
// program: the heap is not async-signal-safe, and the launcher forks with DDS threads running.
constexpr int kAllocatedAfterFork = 99;
volatile sig_atomic_t g_forked_child = 0;

void MarkChild() { g_forked_child = 1; }

const bool kAtforkInstalled = pthread_atfork(nullptr, nullptr, MarkChild) == 0;

}  // namespace

void* operator new(std::size_t size) {
  if (g_forked_child) _exit(kAllocatedAfterFork);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace amdtdc::cli {
namespace {

namespace fs = std::filesystem;

std::string Log(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "amdtdc_tests" / "launch_process";
  fs::create_directories(dir);
  return (dir / (name + ".log")).string();
}

/// Blocks until pid has ended, without reaping it (the group's Reap must still see it).
void WaitEndedUnreaped(pid_t pid) {
  siginfo_t info{};
  ASSERT_EQ(waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOWAIT), 0);
}

TEST(ProcessGroup, ChildGetsItsArgvWithoutAllocatingAfterFork) {
  ASSERT_TRUE(kAtforkInstalled);
  ProcessGroup group("/bin");
  group.Start("true", {"--ignored", "args"}, Log("true"), "true");
  ASSERT_TRUE(group.WaitAll(10000));
  const ProcessGroup::Child& c = group.children().front();
  EXPECT_EQ(c.signal, 0);
  EXPECT_NE(c.exit_code, kAllocatedAfterFork) << "the child allocated between fork and exec";
  EXPECT_EQ(c.exit_code, 0);
}

TEST(ProcessGroup, UserSignalWinsOverAChildThatExitedOfIt) {
  ProcessGroup group("/bin");
  group.Start("true", {}, Log("true-signal"), "true");
  const pid_t pid = group.children().front().pid;
  WaitEndedUnreaped(pid);
  const std::atomic<int> user_signal{SIGINT};
  const ProcessGroup::Ended e = group.Poll(user_signal);
  EXPECT_EQ(e.user_signal, SIGINT);
  EXPECT_EQ(e.died, nullptr) << "a child that exited of the user's Ctrl-C reported as dead";
  // Its end is expected: a later Reap does not report it either.
  EXPECT_EQ(group.Reap(), nullptr);
}

TEST(ProcessGroup, ChildThatEndsUnaskedIsReportedAsDied) {
  ProcessGroup group("/bin");
  group.Start("false", {}, Log("false"), "false");
  WaitEndedUnreaped(group.children().front().pid);
  const std::atomic<int> no_signal{0};
  const ProcessGroup::Ended e = group.Poll(no_signal);
  EXPECT_EQ(e.user_signal, 0);
  ASSERT_NE(e.died, nullptr);
  EXPECT_EQ(e.died->name, "false");
  EXPECT_EQ(e.died->exit_code, 1);
}

TEST(ProcessGroup, StopAllEndsAStoppedChildWithItsSigterm) {
  ProcessGroup group("/bin");
  group.Start("sleep", {"60"}, Log("sleep"), "sleep");
  const pid_t pid = group.children().front().pid;
  ASSERT_EQ(kill(pid, SIGSTOP), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, WUNTRACED), pid);
  ASSERT_TRUE(WIFSTOPPED(status));

  group.StopAll(5000);
  const ProcessGroup::Child& c = group.children().front();
  EXPECT_FALSE(c.running);
  // SIGKILL would mean the SIGTERM waited, unseen, through the whole grace period.
  EXPECT_EQ(c.signal, SIGTERM);
  errno = 0;
  EXPECT_EQ(kill(pid, 0), -1);
  EXPECT_EQ(errno, ESRCH);
}

TEST(ProcessGroup, MissingExecutableIsRefusedBeforeFork) {
  ProcessGroup group("/nonexistent-amdtdc-bin");
  try {
    group.Start("plant", {}, Log("plant"));
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "/nonexistent-amdtdc-bin/amdtdc-plant not found: build it with deploy/setup.sh");
  }
  EXPECT_TRUE(group.children().empty());
}

}  // namespace
}  // namespace amdtdc::cli
