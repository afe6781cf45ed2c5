// The distributed system as a user runs it: `amdtdc launch` with five real Fast DDS processes.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>

#include <cmath>
#include <map>
#include <regex>
#include <set>
#include <thread>

#include "amdtdc/common/csv.hpp"
#include "test_util.hpp"

namespace amdtdc::testing {
namespace {

/// Max |a − b| over a column of two timeseries.csv, relative to max |a|.
double RelativeDifference(const NumericTable& a, const NumericTable& b, std::size_t col) {
  double peak = 0.0, worst = 0.0;
  for (std::size_t r = 0; r < a.rows(); ++r) {
    peak = std::max(peak, std::abs(a.at(r, col)));
    worst = std::max(worst, std::abs(a.at(r, col) - b.at(r, col)));
  }
  return worst / peak;
}

class LockstepEqualsOffline : public ::testing::TestWithParam<const char*> {};

TEST_P(LockstepEqualsOffline, TopAccelerationAndForceAgreeTo1e9OfTheirPeaks) {
  const std::string ratio = GetParam();
  const fs::path dir = TempDir(std::string("lockstep_") + ratio);
  const std::string sets = " --set controller.bhat_over_b=" + ratio;
  const Result launch = RunBin(
      "amdtdc", "launch --mode lockstep --duration 20 --no-figures --domain " +
                    std::to_string(UniqueDomain(std::atoi(ratio.c_str()))) + " --config " +
                    kPreset.string() + sets + " --out " + (dir / "launch").string());
  ASSERT_EQ(launch.exit_code, 0) << launch.output;
  const Result offline = RunBin("amdtdc", "simulate --no-figures --set sim.duration_s=20 --config " +
                                              kPreset.string() + sets + " --out " +
                                              (dir / "offline").string());
  ASSERT_EQ(offline.exit_code, 0) << offline.output;
  const NumericTable a = ReadNumericCsv(dir / "offline/timeseries.csv");
  const NumericTable b = ReadNumericCsv(dir / "launch/timeseries.csv");
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.columns, b.columns);
  EXPECT_LT(RelativeDifference(a, b, 1), 1e-9) << "top-floor acceleration";
  EXPECT_LT(RelativeDifference(a, b, 4), 1e-9) << "applied force";
  EXPECT_LT(RelativeDifference(a, b, 3), 1e-9) << "force command";
  const std::string summary = ReadAll(dir / "launch/summary.json");
  EXPECT_NE(summary.find("\"mode\": \"lockstep\""), std::string::npos);
  EXPECT_NE(summary.find("\"processes\""), std::string::npos);
  EXPECT_EQ(JsonNumber(summary, "lost_commands"), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Ratios, LockstepEqualsOffline, ::testing::Values("1", "5", "100"));

TEST(Launch, DiscoveryTimeoutNamesTheMissingService) {
  const fs::path dir = TempDir("discovery");
  const Result r = RunBin("amdtdc", "launch --mode lockstep --duration 5 --external sensor "
                                    "--discovery-timeout 3 --no-figures --domain " +
                                        std::to_string(UniqueDomain(7)) + " --config " +
                                        kPreset.string() + " --out " + dir.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("discovery timed out after 3 s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("amdtdc-sensor sent no heartbeat"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("amdtdc-controller is waiting for a writer of measurements (sensor)"),
            std::string::npos)
      << r.output;
}

std::set<std::string> ShmFiles() {
  std::set<std::string> files;
  for (const auto& e : fs::directory_iterator("/dev/shm")) files.insert(e.path().filename());
  return files;
}

/// `amdtdc launch` in the background, its output in a file; waits until the loop runs.
struct BackgroundLaunch {
  pid_t pid = -1;
  fs::path log;
  std::map<std::string, pid_t> children;  ///< from "started 5 processes ...: amdtdc-NAME[PID]"

  BackgroundLaunch(const fs::path& dir, int domain) : log(dir / "launch.log") {
    fs::create_directories(dir);
    pid = fork();
    if (pid == 0) {
      const std::string exe = (kBin / "amdtdc").string();
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      execl(exe.c_str(), exe.c_str(), "launch", "--mode", "realtime", "--duration", "60",
            "--no-figures", "--domain", std::to_string(domain).c_str(), "--config",
            kPreset.c_str(), "--out", (dir / "out").c_str(), nullptr);
      _exit(127);
    }
  }

  bool WaitUntilRunning() {
    for (int i = 0; i < 300; ++i) {
      if (Text().find("starting the loop") != std::string::npos) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    std::smatch m;
    std::string rest = Text();
    while (std::regex_search(rest, m, std::regex("amdtdc-([a-z]+)\\[([0-9]+)\\]"))) {
      children[m[1]] = std::stoi(m[2]);
      rest = m.suffix();
    }
    return Text().find("starting the loop") != std::string::npos;
  }

  int Wait() {
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  std::string Text() const { return ReadAll(log); }
};

TEST(Launch, SigtermStopsEveryProcessAndLeavesNoSharedMemory) {
  const std::set<std::string> shm_before = ShmFiles();
  BackgroundLaunch launch(TempDir("sigterm"), UniqueDomain(11));
  ASSERT_TRUE(launch.WaitUntilRunning()) << launch.Text();
  std::this_thread::sleep_for(std::chrono::seconds(1));
  kill(launch.pid, SIGTERM);  // as an operator would
  EXPECT_NE(launch.Wait(), 0);
  EXPECT_NE(launch.Text().find("every service stopped"), std::string::npos) << launch.Text();
  EXPECT_EQ(launch.children.size(), 5u) << launch.Text();
  for (const auto& [name, pid] : launch.children) {
    EXPECT_EQ(kill(pid, 0), -1) << "amdtdc-" << name << " (pid " << pid << ") still running";
  }
  std::set<std::string> leftover;
  for (const std::string& f : ShmFiles()) {
    if (!shm_before.count(f)) leftover.insert(f);
  }
  EXPECT_TRUE(leftover.empty()) << "new files in /dev/shm: " << *leftover.begin();
}

TEST(Launch, ADeadServiceStopsTheOthersAndIsNamed) {
  BackgroundLaunch launch(TempDir("death"), UniqueDomain(12));
  ASSERT_TRUE(launch.WaitUntilRunning()) << launch.Text();
  ASSERT_EQ(launch.children.count("controller"), 1u) << launch.Text();
  const pid_t controller = launch.children["controller"];
  kill(controller, SIGKILL);
  EXPECT_NE(launch.Wait(), 0);
  const std::string text = launch.Text();
  EXPECT_NE(text.find("amdtdc-controller (pid " + std::to_string(controller) +
                      ") was killed by signal 9; stopped the others"),
            std::string::npos)
      << text;
  for (const auto& [name, pid] : launch.children) {
    EXPECT_EQ(kill(pid, 0), -1) << "amdtdc-" << name << " (pid " << pid << ") still running";
  }
}

TEST(Services, MalformedScenarioIsRefusedByEveryServiceWithTheCliMessage) {
  const fs::path dir = TempDir("malformed");
  fs::create_directories(dir);
  const fs::path bad = dir / "bad.yaml";
  std::string text = ReadAll(kPreset);
  text += "\nactuator:\n  force_limit: 5\n";
  std::ofstream(bad) << text;
  const Result cli = RunBin("amdtdc", "simulate --config " + bad.string() + " --out " +
                                          (dir / "out").string());
  ASSERT_EQ(cli.exit_code, 2);
  const std::string message = cli.output.substr(cli.output.find("error: "));
  EXPECT_NE(message.find("unknown key 'actuator.force_limit' (did you mean "
                         "'actuator.force_limit_n'?)"),
            std::string::npos)
      << message;
  for (const char* s : {"wind", "plant", "sensor", "controller", "supervisor"}) {
    const Result r = RunBin(std::string("amdtdc-") + s, "--config " + bad.string() + " --domain " +
                                                            std::to_string(UniqueDomain(13)));
    EXPECT_EQ(r.exit_code, 2) << s;
    EXPECT_EQ(r.output, "amdtdc-" + std::string(s) + ": " + message) << s;
  }
}

}  // namespace
}  // namespace amdtdc::testing
