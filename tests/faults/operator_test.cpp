// An operator drives a running system with `amdtdc ctl` (label `faults`: realtime).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <future>
#include <thread>

#include "../test_util.hpp"

namespace amdtdc::testing {
namespace {

/// Calls `amdtdc ctl ARGS` until it exits 0 or `tries` runs are used (the system may still be
/// starting); returns the last result.
Result CtlUntilDone(const std::string& args, int tries) {
  Result r;
  for (int i = 0; i < tries; ++i) {
    r = RunBin("amdtdc", "ctl " + args);
    if (r.exit_code == 0) return r;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  return r;
}

TEST(Operator, ArmsSafesAndResumesARunningSystem) {
  const int domain = UniqueDomain(57);
  const fs::path dir = TempDir("operator");
  const std::string d = " --domain " + std::to_string(domain);
  auto launch = std::async(std::launch::async, [&] {
    return RunBin("amdtdc", "launch --mode realtime --duration 14 --no-arm --no-figures --config " +
                                kPreset.string() + " --set actuator.force_limit_n=150000" + d +
                                " --out " + dir.string());
  });
  // Not armed: the supervisor is in STANDBY and the actuator applies nothing.
  const Result status = CtlUntilDone("status" + d + " --timeout 5", 10);
  ASSERT_EQ(status.exit_code, 0) << status.output;
  EXPECT_NE(status.output.find("mode STANDBY"), std::string::npos) << status.output;
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const Result arm = CtlUntilDone("arm" + d + " --timeout 5", 3);
  EXPECT_EQ(arm.exit_code, 0) << arm.output;
  EXPECT_NE(arm.output.find("now ACTIVE"), std::string::npos) << arm.output;
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const Result safe = RunBin("amdtdc", "ctl safe" + d);
  EXPECT_EQ(safe.exit_code, 0) << safe.output;
  EXPECT_NE(safe.output.find("now SAFE"), std::string::npos) << safe.output;
  std::this_thread::sleep_for(std::chrono::seconds(1));
  // A latched SAFE stays SAFE on its own; resume brings control back.
  const Result still = RunBin("amdtdc", "ctl status" + d);
  EXPECT_NE(still.output.find("mode SAFE"), std::string::npos) << still.output;
  const Result resume = CtlUntilDone("resume" + d, 3);
  EXPECT_EQ(resume.exit_code, 0) << resume.output;
  EXPECT_NE(resume.output.find("now ACTIVE"), std::string::npos) << resume.output;
  const Result run = launch.get();
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string summary = ReadAll(dir / "summary.json");
  for (const char* reason : {"operator_arm", "operator_safe", "operator_resume"}) {
    EXPECT_NE(summary.find(std::string("\"reason\": \"") + reason), std::string::npos)
        << reason << "\n" << summary;
  }
}

}  // namespace
}  // namespace amdtdc::testing
