#include "amdtdc/config/scenario.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "amdtdc/common/error.hpp"

namespace amdtdc::config {
namespace {

const std::filesystem::path kPreset =
    std::filesystem::path(AMDTDC_SOURCE_DIR) / "deploy/scenarios/paper-5dof.yaml";

std::filesystem::path WriteScenario(const std::string& name, const std::string& text) {
  auto dir = std::filesystem::temp_directory_path() / "amdtdc_config_test";
  std::filesystem::create_directories(dir);
  auto path = dir / name;
  std::ofstream(path) << text;
  return path;
}

const char* const kMinimal =
    "building:\n"
    "  floor_mass_kg: [20000, 20000]\n"
    "  story_stiffness_n_per_m: [3.0e7, 2.0e7]\n"
    "  damping_ratios: [0.02, 0.02]\n";

std::string ErrorOf(const std::string& text, std::vector<Override> overrides = {}) {
  // ctest runs cases in parallel: one file per case.
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info->name();
  for (char& c : name) c = c == '/' ? '_' : c;
  auto path = WriteScenario(name + ".yaml", text);
  try {
    LoadScenario(path, overrides);
  } catch (const InputError& e) {
    std::string msg = e.what();
    const std::string prefix = path.string();
    if (msg.rfind(prefix, 0) == 0) msg = "FILE" + msg.substr(prefix.size());
    return msg;
  }
  return "no error";
}

TEST(LoadScenario, AppliesDefaults) {
  Scenario s = LoadScenario(WriteScenario(std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".yaml", kMinimal), {});
  EXPECT_EQ(s.building.floor_mass_kg.size(), 2u);
  EXPECT_EQ(s.controller.gain.kind, GainConfig::Kind::kRatio);
  EXPECT_DOUBLE_EQ(s.controller.gain.value, 5.0);
  EXPECT_DOUBLE_EQ(s.controller.ref_freq_hz, 0.1);
  EXPECT_DOUBLE_EQ(s.controller.ref_damping, 1.0);
  EXPECT_EQ(s.controller.tde, control::TdeMode::kAligned);
  EXPECT_DOUBLE_EQ(s.sim.dt_s, 0.001);
  EXPECT_EQ(s.sim.steps(), 600000);
  EXPECT_EQ(s.sim.actuation_delay_steps, 0);
  EXPECT_EQ(s.wind.source, WindConfig::Source::kKaimal);
}

TEST(LoadScenario, OverridesReplaceValuesAndGainKind) {
  Scenario s = LoadScenario(WriteScenario(std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".yaml", std::string(kMinimal) +
                                                          "controller:\n  bhat: 1.0e-4\n"),
                            {{"controller.bhat_over_b", "1"}, {"sim.duration_s", "10"},
                             {"building.damping_ratios", "[0.01, 0.03]"}});
  EXPECT_EQ(s.controller.gain.kind, GainConfig::Kind::kRatio);
  EXPECT_DOUBLE_EQ(s.controller.gain.value, 1.0);
  EXPECT_EQ(s.sim.steps(), 10000);
  EXPECT_DOUBLE_EQ(s.building.damping.modal_ratios[1], 0.03);
}

}  // namespace
}  // namespace amdtdc::config

namespace amdtdc::config {
namespace {

struct BadCase {
  const char* name;
  std::string yaml;
  std::vector<Override> overrides;
  std::string message;  ///< FILE stands for the scenario path
};

class BadScenario : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadScenario, StopsWithOneLineNamingFileLineKeyAndValue) {
  const BadCase& c = GetParam();
  const std::string msg = ErrorOf(c.yaml, c.overrides);
  EXPECT_EQ(msg, c.message);
  EXPECT_EQ(msg.find('\n'), std::string::npos);
}

const std::string kB = kMinimal;

INSTANTIATE_TEST_SUITE_P(
    Cases, BadScenario,
    ::testing::Values(
        BadCase{"UnknownKey", kB + "sim:\n  duration: 10\n", {},
                "FILE:6: unknown key 'sim.duration' (did you mean 'sim.duration_s'?)"},
        BadCase{"MisspelledKey", kB + "controller:\n  bhat_over: 2\n", {},
                "FILE:6: unknown key 'controller.bhat_over' (did you mean "
                "'controller.bhat_over_b'?)"},
        BadCase{"UnknownSection", kB + "simulation:\n  dt_s: 1\n", {},
                "FILE:5: unknown section 'simulation': expected building, wind, controller, "
                "actuator, safety or sim"},
        BadCase{"SafetyFractionOutOfRange", kB + "safety:\n  degraded_force_fraction: 1.5\n", {},
                "FILE:6: safety.degraded_force_fraction = 1.5: must be in (0, 1]"},
        BadCase{"SafetyTimeNotPositive", kB + "safety:\n  command_timeout_s: 0\n", {},
                "FILE:6: safety.command_timeout_s = 0: must be a finite number > 0"},
        BadCase{"SafetyStuckTooFew", kB + "safety:\n  stuck_samples: 1\n", {},
                "FILE:6: safety.stuck_samples = 1: expected a whole number >= 2 (samples)"},
        // The tiers' order, checked when the scenario is read (it was only at the plant's
        // start, in nanoseconds).
        BadCase{"TakeoverNotBelowTheGap", kB + "safety:\n  takeover_s: 0.005\n", {},
                "FILE:6: safety.takeover_s = 0.005 s must be below safety.command_timeout_s = "
                "0.005 s: a hot standby takes over before the actuator reports a gap"},
        BadCase{"HoldBelowTheCommandGap", kB + "safety:\n  hold_s: 0.002\n", {},
                "FILE:6: safety.hold_s = 0.002 s must be at least safety.command_timeout_s = "
                "0.005 s: the hold follows the gap"},
        BadCase{"HoldBelowTheMeasurementGap",
                kB + "safety:\n  measurement_gap_s: 0.08\n", {},
                "FILE:6: safety.hold_s = 0.05 s must be at least safety.measurement_gap_s = "
                "0.08 s: the hold follows the gap"},
        BadCase{"WrongType", kB + "sim:\n  dt_s: fast\n", {},
                "FILE:6: sim.dt_s = 'fast': expected a number (s)"},
        BadCase{"ListExpected", kB + "sim:\n  dt_s: [1, 2]\n", {},
                "FILE:6: sim.dt_s = a list: expected a number (s)"},
        BadCase{"NonPositiveMass",
                "building:\n  floor_mass_kg: [20000,\n    -3]\n  story_stiffness_n_per_m: [1, 2]\n"
                "  damping_ratios: [0.02, 0.02]\n",
                {}, "FILE:3: building.floor_mass_kg[1] = -3: must be > 0"},
        BadCase{"ZeroStiffness",
                "building:\n  floor_mass_kg: [1, 2]\n  story_stiffness_n_per_m: [0, 2]\n"
                "  damping_ratios: [0.02, 0.02]\n",
                {}, "FILE:3: building.story_stiffness_n_per_m[0] = 0: must be > 0"},
        BadCase{"DampingAboveOne",
                "building:\n  floor_mass_kg: [1, 2]\n  story_stiffness_n_per_m: [1, 2]\n"
                "  damping_ratios: [0.02, 2]\n",
                {},
                "FILE:4: building.damping_ratios[1] = 2: must be in (0, 1) (a fraction of "
                "critical: 2 % is 0.02)"},
        BadCase{"DampingZero",
                "building:\n  floor_mass_kg: [1, 2]\n  story_stiffness_n_per_m: [1, 2]\n"
                "  damping_ratios: [0, 0.02]\n",
                {},
                "FILE:4: building.damping_ratios[0] = 0: must be in (0, 1) (a fraction of "
                "critical: 2 % is 0.02)"},
        BadCase{"StiffnessCount",
                "building:\n  floor_mass_kg: [1, 2]\n  story_stiffness_n_per_m: [1, 2, 3]\n"
                "  damping_ratios: [0.02, 0.02]\n",
                {},
                "FILE:3: building.story_stiffness_n_per_m has 3 entries: expected 2 (one per "
                "story, as many as building.floor_mass_kg)"},
        BadCase{"DampingCount",
                "building:\n  floor_mass_kg: [1, 2]\n  story_stiffness_n_per_m: [1, 2]\n"
                "  damping_ratios: [0.02]\n",
                {},
                "FILE:4: building.damping_ratios has 1 entries: expected 2 (one per mode, as "
                "many as building.floor_mass_kg)"},
        BadCase{"ZeroDt", kB + "sim:\n  dt_s: 0\n", {},
                "FILE:6: sim.dt_s = 0: must be a finite number > 0"},
        BadCase{"NegativeDuration", kB + "sim:\n  duration_s: -5\n", {},
                "FILE:6: sim.duration_s = -5: must be a finite number > 0"},
        BadCase{"NegativeDelay", kB + "sim:\n  actuation_delay_steps: -1\n", {},
                "FILE:6: sim.actuation_delay_steps = -1: expected a whole number >= 0 (control "
                "periods, 0 = acts at once)"},
        BadCase{"BadTde", kB + "controller:\n  tde: naive\n", {},
                "FILE:6: controller.tde = 'naive': expected aligned or paper"},
        BadCase{"BadWindSource", kB + "wind:\n  source: file\n", {},
                "FILE:6: wind.source = 'file': expected kaimal or csv"},
        BadCase{"CsvWithoutPath", kB + "wind:\n  source: csv\n", {},
                "FILE:6: wind.source = csv but wind.csv is missing: give the path of the wind "
                "load file (relative to the scenario file)"},
        BadCase{"TwoGains", kB + "controller:\n  bhat: 1\n  bhat_over_b: 2\n", {},
                "FILE:7: controller: give only one of controller.bhat, controller.bhat_over_b "
                "and controller.assumed_top_mass_kg"},
        BadCase{"NoBuilding", "sim:\n  dt_s: 0.001\n", {},
                "FILE: building: no building is given: give building.floor_mass_kg and "
                "building.story_stiffness_n_per_m (shear building), or "
                "building.mass_matrix_csv and building.stiffness_matrix_csv (general "
                "building)"},
        BadCase{"YamlSyntax", kB + "sim: [\n", {}, "FILE:6: YAML syntax error: end of sequence flow not found"},
        BadCase{"SetUnknownKey", kB, {{"sim.dt", "1"}},
                "--set sim.dt=1: unknown key 'sim.dt' (did you mean 'sim.dt_s'?)"},
        BadCase{"SetBadValue", kB, {{"sim.dt_s", "-1"}},
                "--set: sim.dt_s = -1: must be a finite number > 0"},
        BadCase{"SetBadList", kB, {{"building.floor_mass_kg", "[1, x]"}},
                "--set: building.floor_mass_kg[1] = 'x': expected a number (kg, bottom floor "
                "first)"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

TEST(LoadScenario, NamesAMissingFile) {
  try {
    LoadScenario("/nonexistent/s.yaml", {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/s.yaml: cannot open scenario file for reading");
  }
}

TEST(ParseOverride, NeedsKeyEqualsValue) {
  EXPECT_EQ(ParseOverride("a.b=3").value, "3");
  EXPECT_THROW(ParseOverride("a.b"), InputError);
}

TEST(LoadScenario, ResolvesWindCsvAgainstTheScenarioFolder) {
  Scenario s = LoadScenario(
      WriteScenario("csvwind.yaml", kB + "wind:\n  source: csv\n  csv: loads/w.csv\n"), {});
  EXPECT_EQ(s.wind.csv, std::filesystem::temp_directory_path() / "amdtdc_config_test/loads/w.csv");
  EXPECT_EQ(s.wind.ramp_s, 0.0);
}

TEST(LoadScenario, ThePresetIsValid) {
  Scenario s = LoadScenario(kPreset, {});
  EXPECT_EQ(s.building.floor_mass_kg.size(), 5u);
  EXPECT_DOUBLE_EQ(s.controller.gain.value, 5.0);
}

}  // namespace
}  // namespace amdtdc::config
