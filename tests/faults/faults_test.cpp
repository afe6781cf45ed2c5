// The fault campaign, one test per row (label `faults`): each runs its row of
// `amdtdc fault-campaign` (a realtime launch of the paper preset at b̂/b = 5 with one injected
// fault) and asserts the row's bounds from its summary.json (docs/safety.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <regex>

#include "../test_util.hpp"

namespace amdtdc::testing {
namespace {

std::string JsonString(const std::string& json, const std::string& key) {
  std::smatch m;
  if (std::regex_search(json, m, std::regex("\"" + key + "\": \"([^\"]*)\""))) return m[1];
  return {};
}

struct Row {
  std::string summary;  ///< DIR/ROW/summary.json
  std::string csv;      ///< DIR/campaign.csv
  int exit_code = -1;
  std::string output;
  double Get(const std::string& key) const { return JsonNumber(summary, key); }
  std::string Text(const std::string& key) const { return JsonString(summary, key); }
};

constexpr double kLimitN = 150000.0;  // actuator.force_limit_n of the preset
constexpr double kHoldS = 0.05;       // safety.hold_s, the default

Row RunRow(const std::string& name, int domain_offset) {
  const fs::path dir = TempDir("faults_" + name);
  const Result r = RunBin("amdtdc", "fault-campaign --only " + name + " --domain " +
                                        std::to_string(UniqueDomain(domain_offset)) +
                                        " --config " + kPreset.string() + " --out " + dir.string());
  Row row;
  row.exit_code = r.exit_code;
  row.output = r.output;
  row.summary = ReadAll(dir / name / "summary.json");
  row.csv = ReadAll(dir / "campaign.csv");
  return row;
}

/// Every row: the campaign judged it within its bounds, and no non-finite force was applied.
void ExpectCampaignPass(const Row& r) {
  EXPECT_EQ(r.exit_code, 0) << r.csv << "\n" << r.output.substr(r.output.size() > 3000 ? r.output.size() - 3000 : 0);
  EXPECT_EQ(r.Get("non_finite_forces"), 0.0) << r.summary;
}

/// The actuator held the force through the gap and went SAFE within hold_s + 10 ms of the
/// last valid command.
void ExpectSafeAfterTheHold(const Row& r) {
  const double last = r.Get("last_valid_command_s");
  EXPECT_GE(r.Get("actuator_safe_at_s"), 0.0) << r.summary;
  EXPECT_GE(r.Get("actuator_safe_at_s") - last, kHoldS - 0.002) << r.summary;  // it held
  EXPECT_LE(r.Get("actuator_safe_at_s") - last, kHoldS + 0.010 + 1e-9) << r.summary;
}

/// Killed or stopped controller: SAFE after the hold, and a smooth release: the top floor
/// within 1.4 × the uncontrolled envelope (a lost controller beats past 1.0 even without any
/// release: tests/release_test.cpp).
void ExpectControllerLossBounds(const Row& r) {
  ExpectSafeAfterTheHold(r);
  EXPECT_LE(r.Get("peak_accel_after_mps2"), 1.4 * r.Get("uncontrolled_envelope_mps2"))
      << r.summary;
  EXPECT_EQ(r.Text("detected_by"), "plant:command_gap") << r.summary;
}

/// A short stall ridden through: the supervisor never went SAFE, and control held.
void ExpectRiddenThrough(const Row& r) {
  EXPECT_EQ(r.Get("safe_transitions"), 0.0) << r.summary;
  EXPECT_NE(r.summary.find("\"stable\": true"), std::string::npos) << r.summary;
  EXPECT_LE(r.Get("normalized_peak_accel"), 0.2) << r.summary;
  EXPECT_EQ(r.Get("samples"), 60000.0) << r.summary;  // these rows run as long as the main job
}

void ExpectSensorBounds(const Row& r, double window_s, const std::string& mode) {
  const double latency = r.Get("detected_at_s") - r.Get("injected_at_s");
  EXPECT_GE(r.Get("detected_at_s"), 0.0) << r.summary;
  EXPECT_LE(latency, window_s + 0.010 + 1e-9) << r.summary;
  // At least as severe as documented: DEGRADED faults may find the host's stall has made the
  // system SAFE already (mode_at_injection says so).
  const std::string reached = r.Text("mode_reached");
  EXPECT_TRUE(reached == mode || reached == "SAFE") << r.summary;
  EXPECT_GT(r.Get("recovered_at_s"), r.Get("injected_at_s")) << r.summary;
}

TEST(FaultCampaign, ControllerKilled) {
  const Row r = RunRow("controller-kill", 41);
  ExpectCampaignPass(r);
  ExpectControllerLossBounds(r);
}

TEST(FaultCampaign, ControllerStoppedAndContinued) {
  const Row r = RunRow("controller-stop", 42);
  ExpectCampaignPass(r);
  ExpectControllerLossBounds(r);
  EXPECT_GT(r.Get("recovered_at_s"), r.Get("injected_at_s") + 0.5) << r.summary;
}

TEST(FaultCampaign, ControllerRestartedResumesWithoutAJump) {
  const Row r = RunRow("controller-restart", 43);
  ExpectCampaignPass(r);
  // Back within the release (0.3 s): ridden through, DEGRADED; later: SAFE.
  const std::string reached = r.Text("mode_reached");
  EXPECT_TRUE(reached == "DEGRADED" || reached == "SAFE") << r.summary;
  EXPECT_GT(r.Get("recovered_at_s"), r.Get("injected_at_s")) << r.summary;
  EXPECT_LE(r.Get("max_force_step_n"), 0.05 * kLimitN) << r.summary;
}

TEST(FaultCampaign, HotStandbyTakesOverWithin10msBumplessly) {
  const Row r = RunRow("standby-takeover", 44);
  ExpectCampaignPass(r);
  EXPECT_GE(r.Get("takeover_at_s"), 0.0) << r.summary;
  EXPECT_LE(r.Get("takeover_at_s") - r.Get("injected_at_s"), 0.010 + 1e-9) << r.summary;
  EXPECT_LE(r.Get("max_force_step_n"), 0.05 * kLimitN) << r.summary;
  // The takeover itself never trips the actuator (a later stall of the host may).
  const double safe_at = r.Get("actuator_safe_at_s");
  EXPECT_TRUE(safe_at < 0.0 || safe_at > r.Get("injected_at_s") + 0.1) << r.summary;
}

TEST(FaultCampaign, SensorDropout) {
  const Row r = RunRow("sensor-dropout", 45);
  ExpectCampaignPass(r);
  ExpectSensorBounds(r, 0.0, "SAFE");
  EXPECT_GT(r.Get("recovered_at_s"), r.Get("injected_at_s") + 1.0) << r.summary;
}

TEST(FaultCampaign, SensorStuck) {
  const Row r = RunRow("sensor-stuck", 46);
  ExpectCampaignPass(r);
  ExpectSensorBounds(r, 0.050, "SAFE");
}

TEST(FaultCampaign, SensorNan) {
  const Row r = RunRow("sensor-nan", 47);
  ExpectCampaignPass(r);
  ExpectSensorBounds(r, 0.0, "DEGRADED");
}

TEST(FaultCampaign, SensorSpike) {
  const Row r = RunRow("sensor-spike", 48);
  ExpectCampaignPass(r);
  ExpectSensorBounds(r, 0.0, "DEGRADED");
}

TEST(FaultCampaign, CommandDelayCountedAndStable) {
  const Row r = RunRow("command-delay", 49);
  ExpectCampaignPass(r);
  EXPECT_NE(r.summary.find("\"stable\": true"), std::string::npos) << r.summary;
  EXPECT_GT(r.Get("late_commands"), 0.0) << r.summary;
}

TEST(FaultCampaign, CommandDropCountedAndStable) {
  const Row r = RunRow("command-drop", 50);
  ExpectCampaignPass(r);
  EXPECT_NE(r.summary.find("\"stable\": true"), std::string::npos) << r.summary;
  EXPECT_NE(r.summary.find("\"code\": \"command_missing\""), std::string::npos) << r.summary;
}

TEST(FaultCampaign, CorruptCommandRejectedNeverApplied) {
  const Row r = RunRow("command-corrupt", 51);
  ExpectCampaignPass(r);
  EXPECT_GE(r.Get("rejected_commands"), 1.0) << r.summary;
  EXPECT_EQ(r.Text("detected_by"), "plant:command_corrupt") << r.summary;
}

TEST(FaultCampaign, PlantKilledTheOthersHoldAndSayWhy) {
  const Row r = RunRow("plant-kill", 52);
  ExpectCampaignPass(r);
  EXPECT_NE(r.summary.find("\"completed\": false"), std::string::npos) << r.summary;
  EXPECT_NE(r.Text("stopped_because").find("amdtdc-plant was killed"), std::string::npos);
  EXPECT_GE(r.Get("supervisor_safe_at_s"), 0.0) << r.summary;
}

TEST(FaultCampaign, SupervisorKilledTheLoopContinues) {
  const Row r = RunRow("supervisor-kill", 53);
  ExpectCampaignPass(r);
  EXPECT_EQ(r.Get("samples"), 21000.0) << r.summary;
  EXPECT_NE(r.summary.find("\"stable\": true"), std::string::npos) << r.summary;
}

TEST(FaultCampaign, SupervisorRestartedTakesUpTheMode) {
  const Row r = RunRow("supervisor-restart", 54);
  ExpectCampaignPass(r);
  EXPECT_EQ(r.Get("samples"), 21000.0) << r.summary;
  EXPECT_NE(r.summary.find("\"code\": \"supervisor_recovered\""), std::string::npos) << r.summary;
}

TEST(FaultCampaign, WindKilledThePlantHoldsAndSaysWhy) {
  const Row r = RunRow("wind-kill", 55);
  ExpectCampaignPass(r);
  EXPECT_EQ(r.Get("samples"), 21000.0) << r.summary;
  const std::string by = r.Text("detected_by");
  EXPECT_TRUE(by == "plant:wind_missing" || by == "supervisor:wind_lost") << r.summary;
}

/// The 30 ms stall of each loop process, and the 500 ms stall of the two that the loop can do
/// without for that long: ridden through.
struct Stall {
  const char* row;
  int domain_offset;
  friend void PrintTo(const Stall& s, std::ostream* os) { *os << s.row; }
};

class RiddenThrough : public ::testing::TestWithParam<Stall> {};

TEST_P(RiddenThrough, NoSafeStableAndNormalisedPeakWithinBound) {
  const Row r = RunRow(GetParam().row, GetParam().domain_offset);
  ExpectCampaignPass(r);
  ExpectRiddenThrough(r);
}

INSTANTIATE_TEST_SUITE_P(
    FaultCampaign, RiddenThrough,
    ::testing::Values(Stall{"controller-stall-30ms", 56}, Stall{"plant-stall-30ms", 57},
                      Stall{"sensor-stall-30ms", 58}, Stall{"wind-stall-30ms", 59},
                      Stall{"supervisor-stall-30ms", 60}, Stall{"wind-stall-500ms", 63},
                      Stall{"supervisor-stall-500ms", 64}),
    [](const ::testing::TestParamInfo<Stall>& i) {
      std::string n = i.param.row;
      std::replace(n.begin(), n.end(), '-', '_');
      return n;
    });

TEST(FaultCampaign, PlantStalled500msGoesSafeAndComesBack) {
  const Row r = RunRow("plant-stall-500ms", 61);
  ExpectCampaignPass(r);
  EXPECT_GE(r.Get("supervisor_safe_at_s"), 0.0) << r.summary;
  EXPECT_GT(r.Get("recovered_at_s"), r.Get("injected_at_s")) << r.summary;
}

TEST(FaultCampaign, SensorStalled500msGoesSafeAfterTheHoldAndComesBack) {
  const Row r = RunRow("sensor-stall-500ms", 62);
  ExpectCampaignPass(r);
  ExpectSafeAfterTheHold(r);
  EXPECT_GT(r.Get("recovered_at_s"), r.Get("injected_at_s") + 0.5) << r.summary;
}

}  // namespace
}  // namespace amdtdc::testing
