// The amdtdc command line, run as a separate process on real files.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "amdtdc/common/csv.hpp"
#include "test_util.hpp"

namespace {

using namespace amdtdc::testing;

Result Amdtdc(const std::string& args) { return RunBin("amdtdc", args); }

void ExpectNoNonFinite(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (ext != ".csv" && ext != ".json") continue;
    // Quoted JSON strings may mention .inf (e.g. the scenario's "no force limit"); numbers never.
    std::string text;
    bool quoted = false;
    for (char c : ReadAll(e.path())) {
      if (c == '"') quoted = !quoted;
      if (!quoted) text += c;
    }
    for (const char* bad : {"nan", "NaN", "inf", "Inf"}) {
      EXPECT_EQ(text.find(bad), std::string::npos) << bad << " in " << e.path();
    }
  }
}

TEST(Simulate, WritesSummaryTimeseriesAndFigures) {
  const fs::path out = TempDir("simulate");
  const Result r = Amdtdc("simulate --config " + kPreset.string() +
                       " --set sim.duration_s=60 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string summary = ReadAll(out / "summary.json");
  for (const char* key :
       {"\"stable\": true", "\"bhat\"", "\"b_true\"", "\"bhat_over_b\": 5", "\"steps\": 60000",
        "\"wall_time_s\"", "\"controlled\"", "\"uncontrolled\"", "\"peak_top_accel_mps2\"",
        "\"rms_top_accel_mps2\"", "\"peak_force_n\"", "\"rms_force_n\"", "\"peak_top_disp_m\"",
        "\"normalized_peak_accel\"", "\"normalized_rms_accel\""}) {
    EXPECT_NE(summary.find(key), std::string::npos) << key;
  }
  const amdtdc::NumericTable ts = amdtdc::ReadNumericCsv(out / "timeseries.csv");
  EXPECT_EQ(ts.columns[0], "t_s");
  EXPECT_EQ(ts.columns[1], "top_accel_controlled_mps2");
  EXPECT_EQ(ts.columns[2], "top_accel_uncontrolled_mps2");
  EXPECT_EQ(ts.columns.size(), 7u + 2 * 5);
  EXPECT_EQ(ts.rows(), 6000u);  // every 10th of 60 000 samples
  EXPECT_GT(fs::file_size(out / "timeseries.png"), 10000u);
  EXPECT_GT(fs::file_size(out / "psd.png"), 10000u);
  ExpectNoNonFinite(out);
}

TEST(Simulate, DivergedRunStopsCleanlyWithoutNonFiniteOutput) {
  const fs::path out = TempDir("diverged");
  const Result r = Amdtdc("simulate --config " + kPreset.string() +
                       " --set controller.bhat_over_b=0.3 --allow-unstable --out " +
                       out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("DIVERGED"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("limit 100 × the uncontrolled peak"), std::string::npos) << r.output;
  const std::string summary = ReadAll(out / "summary.json");
  EXPECT_NE(summary.find("\"stable\": false"), std::string::npos);
  EXPECT_NE(summary.find("\"stopped_at_s\""), std::string::npos);
  ExpectNoNonFinite(out);
}

TEST(Simulate, RefusesGainBelowTheBoundWithoutFlag) {
  const fs::path out = TempDir("refused");
  const Result r = Amdtdc("simulate --config " + kPreset.string() +
                       " --set controller.bhat_over_b=0.4 --out " + out.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("stability bound b/2 = 2.5e-05 1/kg (Eq. 26)"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("--allow-unstable"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}

TEST(Simulate, ScenarioErrorIsOneLineAndLeavesNoOutput) {
  const fs::path out = TempDir("bad_scenario");
  const Result r =
      Amdtdc("simulate --config " + kPreset.string() + " --set sim.dt_s=0 --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "amdtdc: error: --set: sim.dt_s = 0: must be a finite number > 0\n");
  EXPECT_FALSE(fs::exists(out));
}

struct BadWind {
  const char* name;
  std::string csv;
  std::string message_after_file;  ///< what follows "FILE"
};

class BadWindCsv : public ::testing::TestWithParam<BadWind> {};

TEST_P(BadWindCsv, IsRefusedWithFileLineAndField) {
  const fs::path dir = TempDir(std::string("wind_") + GetParam().name);
  fs::create_directories(dir);
  const fs::path csv = dir / "wind.csv";
  std::ofstream(csv) << GetParam().csv;
  const fs::path out = dir / "out";
  const Result r = Amdtdc("simulate --config " + kPreset.string() +
                       " --set wind.source=csv --set wind.csv=" + csv.string() +
                       " --set sim.duration_s=0.002 --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "amdtdc: error: " + csv.string() + GetParam().message_after_file + "\n");
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadWindCsv,
    ::testing::Values(
        BadWind{"Header", "time,f_n\n0,1\n0.001,2\n0.002,3\n",
                ":1: header column 1 = 'time': expected 't_s'"},
        BadWind{"Nan", "t_s,f_n\n0,1\n0.001,nan\n0.002,3\n",
                ":3: column f_n = nan: expected a finite number"},
        BadWind{"NonUniform", "t_s,f_n\n0,1\n0.001,2\n0.0025,3\n",
                ":4: t_s = 0.0025: expected 0.002 (uniform step of sim.dt_s = 0.001 s)"},
        BadWind{"Mismatched", "t_s,f_n\n0,1\n0.002,2\n0.004,3\n",
                ":3: t_s = 0.002: step 0.002 s does not match sim.dt_s = 0.001 s"},
        BadWind{"ColumnCount", "t_s,a,b,c\n0,1,2,3\n0.001,1,2,3\n0.002,1,2,3\n",
                ": has 3 force columns: expected 1 (same load on every floor) or 5 (one per "
                "floor, bottom to top)"}),
    [](const ::testing::TestParamInfo<BadWind>& info) { return std::string(info.param.name); });

TEST(Wind, ExportedLoadReplaysToTheSameResponse) {
  const fs::path dir = TempDir("wind_roundtrip");
  const fs::path csv = dir / "wind.csv";
  Result r = Amdtdc("wind --config " + kPreset.string() + " --set sim.duration_s=20 --out " +
                 csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const amdtdc::NumericTable t = amdtdc::ReadNumericCsv(csv);
  ASSERT_EQ(t.columns.size(), 6u);
  EXPECT_EQ(t.columns[0], "t_s");
  EXPECT_EQ(t.columns[5], "f5_n");
  EXPECT_EQ(t.rows(), 20000u);
  r = Amdtdc("simulate --no-figures --config " + kPreset.string() +
          " --set sim.duration_s=20 --out " + (dir / "kaimal").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = Amdtdc("simulate --no-figures --config " + kPreset.string() +
          " --set sim.duration_s=20 --set wind.source=csv --set wind.csv=" + csv.string() +
          " --out " + (dir / "csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const amdtdc::NumericTable a = amdtdc::ReadNumericCsv(dir / "kaimal/timeseries.csv");
  const amdtdc::NumericTable b = amdtdc::ReadNumericCsv(dir / "csv/timeseries.csv");
  ASSERT_EQ(a.rows(), b.rows());
  double peak = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < a.rows(); ++i) {
    peak = std::max(peak, std::abs(a.at(i, 2)));
    worst = std::max(worst, std::abs(a.at(i, 2) - b.at(i, 2)));
  }
  // The CSV keeps 12 significant digits of each force.
  EXPECT_LT(worst, 1e-9 * peak);
}

TEST(Sweep, WritesTheDocumentedColumnsAndFig5) {
  const fs::path out = TempDir("sweep");
  const Result r = Amdtdc("sweep --config " + kPreset.string() +
                       " --set sim.duration_s=60 --ratios 0.51,1,5 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = ReadAll(out / "sweep.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "bhat_over_b,stable,normalized_peak_accel,normalized_rms_accel,peak_force_n,"
            "rms_force_n");
  EXPECT_EQ(amdtdc::ReadNumericCsv(out / "sweep.csv").rows(), 3u);
  EXPECT_GT(fs::file_size(out / "fig5.png"), 10000u);
}

TEST(Sweep, RefusesBothOrNeitherRatioOption) {
  const Result r = Amdtdc("sweep --config " + kPreset.string() + " --out /tmp/x");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "amdtdc: error: sweep: give exactly one of --ratios A,B,C and "
                      "--ratios-log LO:HI:COUNT\n");
}

TEST(FitBuilding, ReproducesThePresetStiffnesses) {
  const Result r = Amdtdc("fit-building --masses-kg 20000,20000,20000,20000,20000 "
                       "--freqs-hz 0.52,1.73,2.95,3.68,5.38");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string preset = ReadAll(kPreset);
  const std::string key = "story_stiffness_n_per_m: [";
  const std::size_t p = preset.find(key);
  ASSERT_NE(p, std::string::npos);
  std::vector<double> want;
  std::stringstream list(preset.substr(p + key.size(), preset.find(']', p) - p - key.size()));
  for (std::string item; std::getline(list, item, ',');) want.push_back(std::stod(item));
  const std::size_t chosen = r.output.find("* solution");
  ASSERT_NE(chosen, std::string::npos) << r.output;
  const std::size_t open = r.output.find('[', chosen);
  std::stringstream got_list(r.output.substr(open + 1, r.output.find(']', open) - open - 1));
  std::vector<double> got;
  for (std::string item; std::getline(got_list, item, ',');) got.push_back(std::stod(item));
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(got[i], want[i], 1e-9 * want[i]) << "story " << i + 1;
  }
}

TEST(Launch, BadFaultSpecIsRefusedBeforeAnythingStarts) {
  const fs::path dir = TempDir("badfault");
  const Result r = Amdtdc("launch --mode realtime --duration 5 --config " + kPreset.string() +
                          " --set actuator.force_limit_n=150000 --fault command:drop=10@2+1 --out " +
                          dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--fault 'command:drop=10@2+1': the drop value needs a % sign"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "logs")) << "nothing may have started";
}

TEST(Launch, FaultsNeedRealtimeAndAForceLimit) {
  const fs::path dir = TempDir("faultmode");
  const Result lockstep = Amdtdc("launch --mode lockstep --duration 5 --config " +
                                 kPreset.string() + " --fault controller:kill@2 --out " +
                                 dir.string());
  EXPECT_EQ(lockstep.exit_code, 2);
  EXPECT_NE(lockstep.output.find("--fault needs --mode realtime"), std::string::npos)
      << lockstep.output;
  const Result no_limit = Amdtdc("launch --mode realtime --duration 5 --config " +
                                 kPreset.string() + " --fault controller:kill@2 --out " +
                                 dir.string());
  EXPECT_EQ(no_limit.exit_code, 2);
  EXPECT_NE(no_limit.output.find("actuator.force_limit_n is .inf"), std::string::npos)
      << no_limit.output;
  const Result late = Amdtdc("launch --mode realtime --duration 5 --config " + kPreset.string() +
                             " --set actuator.force_limit_n=1e5 --fault wind:kill@7 --out " +
                             dir.string());
  EXPECT_EQ(late.exit_code, 2);
  EXPECT_NE(late.output.find("not before the end of the run"), std::string::npos) << late.output;
}

TEST(Ctl, WithoutASupervisorSaysSoAndExits3) {
  const Result r = Amdtdc("ctl status --domain 231 --timeout 0.5");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("no supervisor status on domain 231"), std::string::npos) << r.output;
}

TEST(FaultCampaign, UnknownRowIsRefused) {
  const Result r = Amdtdc("fault-campaign --config " + kPreset.string() +
                          " --only controller-explode --out " + TempDir("badrow").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--only controller-explode: no such row; rows: controller-kill"),
            std::string::npos)
      << r.output;
}

TEST(Cli, UnknownOptionExitsNonZero) {
  const Result r = Amdtdc("simulate --config x.yaml --out o --bogus");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--bogus"), std::string::npos);
}

}  // namespace

namespace {

TEST(Commands, AnUnknownCommandIsAnErrorEvenWithHelp) {
  for (const char* args : {"simulat --help", "foo"}) {
    const Result r = Amdtdc(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_NE(r.output.find("unknown command '" + std::string(args).substr(0, std::string(args).find(' ')) +
                            "': expected one of simulate,"),
              std::string::npos)
        << r.output;
  }
  EXPECT_EQ(Amdtdc("modes --help").exit_code, 0);
}

TEST(Modes, ReportsTheNeededCountAndWritesItsFiles) {
  const fs::path out = TempDir("modes");
  const Result r = Amdtdc("modes --config " + kPreset.string() +
                          " --set sim.duration_s=30 --modes 1,3,4 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("needed: building.modes: "), std::string::npos) << r.output;
  const amdtdc::NumericTable t = amdtdc::ReadNumericCsv(out / "modes.csv");
  ASSERT_EQ(t.rows(), 3u);
  EXPECT_EQ(t.at(0, 0), 1.0);
  EXPECT_EQ(t.at(2, 0), 4.0);
  EXPECT_TRUE(fs::exists(out / "modes.json"));
  const Result bad = Amdtdc("modes --config " + kPreset.string() + " --accuracy 2");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--accuracy"), std::string::npos) << bad.output;
}

}  // namespace
