#include "amdtdc/common/fault_spec.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "amdtdc/common/error.hpp"

namespace amdtdc::fault {
namespace {

std::string MessageOf(const std::string& text) {
  try {
    ParseFaultSpec(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

constexpr const char* kAllForms =
    "accepted forms: controller:kill@T, controller:stop@T+D, controller:restart@T, "
    "sensor:dropout@T+D, sensor:stuck@T+D, sensor:nan@T, sensor:spike[=X]@T, sensor:stop@T+D, "
    "command:delay=Xms@T+D, command:drop=P%@T+D, command:corrupt@T[+D], plant:kill@T, "
    "plant:stop@T+D, supervisor:kill@T, supervisor:restart@T, supervisor:stop@T+D, wind:kill@T, "
    "wind:stop@T+D (T, D in simulated seconds, T >= 0, "
    "D > 0; spike X in m/s², default 10)";

struct Accepted {
  const char* text;
  Target target;
  Kind kind;
  double at_s;
  double duration_s;
  double value;
  bool process;
};

TEST(ParseFaultSpec, AcceptsEveryForm) {
  const Accepted cases[] = {
      {"controller:kill@5", Target::kController, Kind::kKill, 5, 0, 0, true},
      {"controller:stop@5+2", Target::kController, Kind::kStop, 5, 2, 0, true},
      {"controller:restart@0", Target::kController, Kind::kRestart, 0, 0, 0, true},
      {"sensor:dropout@5+0.5", Target::kSensor, Kind::kDropout, 5, 0.5, 0, false},
      {"sensor:stuck@1.25+3", Target::kSensor, Kind::kStuck, 1.25, 3, 0, false},
      {"sensor:nan@7", Target::kSensor, Kind::kNan, 7, 0, 0, false},
      {"sensor:spike@7", Target::kSensor, Kind::kSpike, 7, 0, 10, false},
      {"sensor:spike=-2.5@7", Target::kSensor, Kind::kSpike, 7, 0, -2.5, false},
      {"command:delay=5ms@4+2", Target::kCommand, Kind::kDelay, 4, 2, 5, false},
      {"command:delay=0.5ms@4+2", Target::kCommand, Kind::kDelay, 4, 2, 0.5, false},
      {"command:drop=10%@5+2", Target::kCommand, Kind::kDrop, 5, 2, 10, false},
      {"command:drop=100%@5+2", Target::kCommand, Kind::kDrop, 5, 2, 100, false},
      {"command:corrupt@5", Target::kCommand, Kind::kCorrupt, 5, 0, 0, false},
      {"command:corrupt@5+0.1", Target::kCommand, Kind::kCorrupt, 5, 0.1, 0, false},
      {"plant:kill@9", Target::kPlant, Kind::kKill, 9, 0, 0, true},
      {"supervisor:kill@3", Target::kSupervisor, Kind::kKill, 3, 0, 0, true},
      {"supervisor:restart@3", Target::kSupervisor, Kind::kRestart, 3, 0, 0, true},
      {"wind:kill@2", Target::kWind, Kind::kKill, 2, 0, 0, true},
      {"wind:stop@2+0.5", Target::kWind, Kind::kStop, 2, 0.5, 0, true},
      {"plant:stop@2+0.03", Target::kPlant, Kind::kStop, 2, 0.03, 0, true},
      {"sensor:stop@2+0.03", Target::kSensor, Kind::kStop, 2, 0.03, 0, true},
      {"supervisor:stop@2+0.5", Target::kSupervisor, Kind::kStop, 2, 0.5, 0, true},
      {"sensor:nan@1e+1", Target::kSensor, Kind::kNan, 10, 0, 0, false},  // exponent, not +D
      {"sensor:stuck@1e+1+2e-1", Target::kSensor, Kind::kStuck, 10, 0.2, 0, false},
  };
  for (const Accepted& c : cases) {
    SCOPED_TRACE(c.text);
    const FaultSpec s = ParseFaultSpec(c.text);
    EXPECT_EQ(s.text, c.text);
    EXPECT_EQ(s.target, c.target);
    EXPECT_EQ(s.kind, c.kind);
    EXPECT_DOUBLE_EQ(s.at_s, c.at_s);
    EXPECT_DOUBLE_EQ(s.duration_s, c.duration_s);
    EXPECT_DOUBLE_EQ(s.value, c.value);
    EXPECT_EQ(s.process(), c.process);
    EXPECT_EQ(s.message(), !c.process);
  }
}

TEST(ParseFaultSpec, NamesTargetsAndKindsAsTheGrammarDoes) {
  EXPECT_STREQ(TargetName(Target::kController), "controller");
  EXPECT_STREQ(TargetName(Target::kSensor), "sensor");
  EXPECT_STREQ(TargetName(Target::kCommand), "command");
  EXPECT_STREQ(TargetName(Target::kPlant), "plant");
  EXPECT_STREQ(TargetName(Target::kSupervisor), "supervisor");
  EXPECT_STREQ(TargetName(Target::kWind), "wind");
  const std::vector<std::pair<Kind, const char*>> kinds = {
      {Kind::kKill, "kill"},       {Kind::kStop, "stop"},   {Kind::kRestart, "restart"},
      {Kind::kDropout, "dropout"}, {Kind::kStuck, "stuck"}, {Kind::kNan, "nan"},
      {Kind::kSpike, "spike"},     {Kind::kDelay, "delay"}, {Kind::kDrop, "drop"},
      {Kind::kCorrupt, "corrupt"}};
  for (const auto& [kind, name] : kinds) EXPECT_STREQ(KindName(kind), name);
}

TEST(ParseFaultSpec, RejectsAMalformedSpecListingEveryForm) {
  EXPECT_EQ(MessageOf(""),
            std::string("--fault '': expected TARGET:KIND[=VALUE]@T[+D]; ") + kAllForms);
  EXPECT_EQ(MessageOf("kill@5"),
            std::string("--fault 'kill@5': expected TARGET:KIND[=VALUE]@T[+D]; ") + kAllForms);
  EXPECT_EQ(MessageOf("actuator:kill@5"),
            std::string("--fault 'actuator:kill@5': unknown target 'actuator'; ") + kAllForms);
  EXPECT_EQ(MessageOf("Sensor:nan@5"),
            std::string("--fault 'Sensor:nan@5': unknown target 'Sensor'; ") + kAllForms);
}

TEST(ParseFaultSpec, RejectsAKindTheTargetDoesNotHaveListingItsForms) {
  EXPECT_EQ(MessageOf("sensor:kill@5"),
            "--fault 'sensor:kill@5': sensor has no fault 'kill'; it accepts sensor:dropout@T+D, "
            "sensor:stuck@T+D, sensor:nan@T, sensor:spike[=X]@T, sensor:stop@T+D");
  EXPECT_EQ(MessageOf("controller:drop=10%@5+2"),
            "--fault 'controller:drop=10%@5+2': controller has no fault 'drop'; it accepts "
            "controller:kill@T, controller:stop@T+D, controller:restart@T");
  EXPECT_EQ(MessageOf("command:@5"),
            "--fault 'command:@5': command has no fault ''; it accepts command:delay=Xms@T+D, "
            "command:drop=P%@T+D, command:corrupt@T[+D]");
  EXPECT_EQ(MessageOf("plant:restart@5"),
            "--fault 'plant:restart@5': plant has no fault 'restart'; it accepts plant:kill@T, "
            "plant:stop@T+D");
  EXPECT_EQ(MessageOf("supervisor:dropout@5+1"),
            "--fault 'supervisor:dropout@5+1': supervisor has no fault 'dropout'; it accepts "
            "supervisor:kill@T, supervisor:restart@T, supervisor:stop@T+D");
  EXPECT_EQ(MessageOf("wind:restart@5"),
            "--fault 'wind:restart@5': wind has no fault 'restart'; it accepts wind:kill@T, "
            "wind:stop@T+D");
}

TEST(ParseFaultSpec, RejectsAMissingTime) {
  EXPECT_EQ(MessageOf("sensor:nan"),
            "--fault 'sensor:nan': missing @T (when, in simulated seconds since the loop "
            "started), e.g. sensor:nan@5");
  EXPECT_EQ(MessageOf("command:drop=10%"),
            "--fault 'command:drop=10%': missing @T (when, in simulated seconds since the loop "
            "started), e.g. command:drop=10%@5+2");
}

TEST(ParseFaultSpec, RejectsABadTime) {
  EXPECT_EQ(MessageOf("sensor:nan@"),
            "--fault 'sensor:nan@': the time '' after @ is not a number of seconds, e.g. "
            "sensor:nan@5");
  EXPECT_EQ(MessageOf("sensor:nan@5s"),
            "--fault 'sensor:nan@5s': the time '5s' after @ is not a number of seconds, e.g. "
            "sensor:nan@5");
  EXPECT_EQ(MessageOf("sensor:nan@5@6"),
            "--fault 'sensor:nan@5@6': the time '5@6' after @ is not a number of seconds, e.g. "
            "sensor:nan@5");
  EXPECT_EQ(MessageOf("controller:kill@-1"),
            "--fault 'controller:kill@-1': the time '-1' after @ must be >= 0 s, e.g. "
            "controller:kill@5");
  EXPECT_EQ(MessageOf("controller:kill@inf"),
            "--fault 'controller:kill@inf': the time 'inf' after @ must be >= 0 s, e.g. "
            "controller:kill@5");
  EXPECT_EQ(MessageOf("controller:kill@nan"),
            "--fault 'controller:kill@nan': the time 'nan' after @ must be >= 0 s, e.g. "
            "controller:kill@5");
}

TEST(ParseFaultSpec, RejectsAMissingDurationWhereOneIsRequired) {
  EXPECT_EQ(MessageOf("controller:stop@5"),
            "--fault 'controller:stop@5': stop needs a duration +D in seconds, e.g. "
            "controller:stop@5+2");
  EXPECT_EQ(MessageOf("sensor:dropout@5"),
            "--fault 'sensor:dropout@5': dropout needs a duration +D in seconds, e.g. "
            "sensor:dropout@5+0.5");
  EXPECT_EQ(MessageOf("sensor:stuck@5"),
            "--fault 'sensor:stuck@5': stuck needs a duration +D in seconds, e.g. "
            "sensor:stuck@5+0.5");
  EXPECT_EQ(MessageOf("command:delay=5ms@5"),
            "--fault 'command:delay=5ms@5': delay needs a duration +D in seconds, e.g. "
            "command:delay=5ms@5+2");
  EXPECT_EQ(MessageOf("command:drop=10%@5"),
            "--fault 'command:drop=10%@5': drop needs a duration +D in seconds, e.g. "
            "command:drop=10%@5+2");
}

TEST(ParseFaultSpec, RejectsADurationWhereNoneIsTaken) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"controller:kill@5+1", "kill takes no duration +D, e.g. controller:kill@5"},
      {"controller:restart@5+1", "restart takes no duration +D, e.g. controller:restart@5"},
      {"sensor:nan@5+1", "nan takes no duration +D, e.g. sensor:nan@5"},
      {"sensor:spike=3@5+1", "spike takes no duration +D, e.g. sensor:spike=10@5"},
      {"plant:kill@5+1", "kill takes no duration +D, e.g. plant:kill@5"},
      {"supervisor:kill@5+1", "kill takes no duration +D, e.g. supervisor:kill@5"},
      {"supervisor:restart@5+1", "restart takes no duration +D, e.g. supervisor:restart@5"},
      {"wind:kill@5+1", "kill takes no duration +D, e.g. wind:kill@5"},
  };
  for (const auto& [text, what] : cases)
    EXPECT_EQ(MessageOf(text), "--fault '" + text + "': " + what);
}

TEST(ParseFaultSpec, RejectsABadDuration) {
  EXPECT_EQ(MessageOf("controller:stop@5+"),
            "--fault 'controller:stop@5+': the duration '' after + is not a number of seconds, "
            "e.g. controller:stop@5+2");
  EXPECT_EQ(MessageOf("controller:stop@5+2s"),
            "--fault 'controller:stop@5+2s': the duration '2s' after + is not a number of "
            "seconds, e.g. controller:stop@5+2");
  EXPECT_EQ(MessageOf("command:corrupt@5+0"),
            "--fault 'command:corrupt@5+0': the duration '0' after + must be > 0 s, e.g. "
            "command:corrupt@5");
  EXPECT_EQ(MessageOf("sensor:stuck@5+-1"),
            "--fault 'sensor:stuck@5+-1': the duration '-1' after + must be > 0 s, e.g. "
            "sensor:stuck@5+0.5");
  EXPECT_EQ(MessageOf("sensor:dropout@5+inf"),
            "--fault 'sensor:dropout@5+inf': the duration 'inf' after + must be > 0 s, e.g. "
            "sensor:dropout@5+0.5");
}

TEST(ParseFaultSpec, RejectsAValueWhereNoneIsTaken) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"controller:kill=1@5", "kill takes no value, e.g. controller:kill@5"},
      {"controller:stop=1@5+2", "stop takes no value, e.g. controller:stop@5+2"},
      {"sensor:dropout=1@5+1", "dropout takes no value, e.g. sensor:dropout@5+0.5"},
      {"sensor:stuck=1@5+1", "stuck takes no value, e.g. sensor:stuck@5+0.5"},
      {"sensor:nan=1@5", "nan takes no value, e.g. sensor:nan@5"},
      {"command:corrupt=1@5", "corrupt takes no value, e.g. command:corrupt@5"},
      {"wind:kill=@5", "kill takes no value, e.g. wind:kill@5"},
  };
  for (const auto& [text, what] : cases)
    EXPECT_EQ(MessageOf(text), "--fault '" + text + "': " + what);
}

TEST(ParseFaultSpec, RejectsABadSpike) {
  EXPECT_EQ(MessageOf("sensor:spike=big@5"),
            "--fault 'sensor:spike=big@5': the spike value 'big' is not a number (m/s²), e.g. "
            "sensor:spike=10@5");
  EXPECT_EQ(MessageOf("sensor:spike=@5"),
            "--fault 'sensor:spike=@5': the spike value '' is not a number (m/s²), e.g. "
            "sensor:spike=10@5");
  EXPECT_EQ(MessageOf("sensor:spike=0@5"),
            "--fault 'sensor:spike=0@5': the spike value '0' must be finite and non-zero (m/s²), "
            "e.g. sensor:spike=10@5");
  EXPECT_EQ(MessageOf("sensor:spike=inf@5"),
            "--fault 'sensor:spike=inf@5': the spike value 'inf' must be finite and non-zero "
            "(m/s²), e.g. sensor:spike=10@5");
}

TEST(ParseFaultSpec, RejectsABadDelay) {
  EXPECT_EQ(MessageOf("command:delay@5+2"),
            "--fault 'command:delay@5+2': the delay needs a value in ms, e.g. "
            "command:delay=5ms@5+2");
  EXPECT_EQ(MessageOf("command:delay=5@5+2"),
            "--fault 'command:delay=5@5+2': the delay value needs the unit ms, e.g. "
            "command:delay=5ms@5+2");
  EXPECT_EQ(MessageOf("command:delay=5s@5+2"),
            "--fault 'command:delay=5s@5+2': the delay value needs the unit ms, e.g. "
            "command:delay=5ms@5+2");
  EXPECT_EQ(MessageOf("command:delay=ms@5+2"),
            "--fault 'command:delay=ms@5+2': the delay value 'ms' is not a number of ms, e.g. "
            "command:delay=5ms@5+2");
  EXPECT_EQ(MessageOf("command:delay=0ms@5+2"),
            "--fault 'command:delay=0ms@5+2': the delay value '0ms' must be > 0 ms, e.g. "
            "command:delay=5ms@5+2");
  EXPECT_EQ(MessageOf("command:delay=-3ms@5+2"),
            "--fault 'command:delay=-3ms@5+2': the delay value '-3ms' must be > 0 ms, e.g. "
            "command:delay=5ms@5+2");
  EXPECT_EQ(MessageOf("command:delay=infms@5+2"),
            "--fault 'command:delay=infms@5+2': the delay value 'infms' must be > 0 ms, e.g. "
            "command:delay=5ms@5+2");
}

TEST(ParseFaultSpec, RejectsABadDrop) {
  EXPECT_EQ(MessageOf("command:drop=10@5+2"),
            "--fault 'command:drop=10@5+2': the drop value needs a % sign, e.g. "
            "command:drop=10%@5+2");
  EXPECT_EQ(MessageOf("command:drop@5+2"),
            "--fault 'command:drop@5+2': the drop needs a value in %, e.g. command:drop=10%@5+2");
  EXPECT_EQ(MessageOf("command:drop=ten%@5+2"),
            "--fault 'command:drop=ten%@5+2': the drop value 'ten%' is not a percentage, e.g. "
            "command:drop=10%@5+2");
  EXPECT_EQ(MessageOf("command:drop=0%@5+2"),
            "--fault 'command:drop=0%@5+2': the drop value '0%' must be in (0, 100] %, e.g. "
            "command:drop=10%@5+2");
  EXPECT_EQ(MessageOf("command:drop=100.5%@5+2"),
            "--fault 'command:drop=100.5%@5+2': the drop value '100.5%' must be in (0, 100] %, "
            "e.g. command:drop=10%@5+2");
  EXPECT_EQ(MessageOf("command:drop=nan%@5+2"),
            "--fault 'command:drop=nan%@5+2': the drop value 'nan%' must be in (0, 100] %, e.g. "
            "command:drop=10%@5+2");
}

TEST(ParseFaultList, SplitsOnSemicolonsAndSkipsEmptyItems) {
  EXPECT_TRUE(ParseFaultList("").empty());
  EXPECT_TRUE(ParseFaultList(" ; ").empty());
  const std::vector<FaultSpec> specs =
      ParseFaultList("sensor:nan@5; command:drop=10%@4+2;;controller:kill@8;");
  ASSERT_EQ(specs.size(), 3u);
  EXPECT_EQ(specs[0].text, "sensor:nan@5");
  EXPECT_EQ(specs[1].kind, Kind::kDrop);
  EXPECT_EQ(specs[1].text, "command:drop=10%@4+2");
  EXPECT_EQ(specs[2].target, Target::kController);
}

TEST(ParseFaultList, ThrowsForTheFirstBadItem) {
  EXPECT_THROW(ParseFaultList("sensor:nan@5;sensor:nan"), InputError);
  try {
    ParseFaultList("sensor:nan@5;command:drop=10@5+2;wind:kill");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--fault 'command:drop=10@5+2': the drop value needs a % sign, e.g. "
              "command:drop=10%@5+2");
  }
}

TEST(FormatFaultList, IsTheInverseOfParseFaultList) {
  const std::string list = "sensor:nan@5;command:drop=10%@4+2;controller:stop@1+0.5";
  EXPECT_EQ(FormatFaultList(ParseFaultList(list)), list);
  EXPECT_EQ(FormatFaultList({}), "");
  const std::vector<FaultSpec> again = ParseFaultList(FormatFaultList(ParseFaultList(list)));
  ASSERT_EQ(again.size(), 3u);
  EXPECT_DOUBLE_EQ(again[2].duration_s, 0.5);
}

}  // namespace
}  // namespace amdtdc::fault
