// SupervisorMachine driven with explicit times (ns): alarms, operator requests and health ticks.
#include "amdtdc/safety/supervisor_machine.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace amdtdc::safety {

// Readable mode names in failure messages.
void PrintTo(Mode m, std::ostream* os) { *os << ModeName(m); }

void PrintTo(const Decision& d, std::ostream* os) {
  *os << ModeName(d.from) << "→" << ModeName(d.to) << " (" << d.code << ": "
      << d.reason << (d.direct ? ", direct" : "") << (d.latched ? ", latched" : "") << ")";
}

namespace {

using Codes = std::vector<std::string>;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kReadmitNs = 200 * kMs;
constexpr std::int64_t kT0 = 1'000 * kMs;  // an arbitrary start, away from 0

bool Has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// ActiveAlarms as a set: its order is not part of the contract.
Codes Sorted(Codes codes) {
  std::sort(codes.begin(), codes.end());
  return codes;
}

/// Every service alive, the loop running and streaming, the actuator following ACTIVE.
Health Healthy() {
  Health h;
  h.plant_running = true;
  h.plant_stream_ok = true;
  h.actuator = Mode::kActive;
  h.any_controller_alive = true;
  return h;
}

Health Lost(std::vector<std::string> lost, bool any_controller_alive) {
  Health h = Healthy();
  h.lost = std::move(lost);
  h.any_controller_alive = any_controller_alive;
  return h;
}

::testing::AssertionResult IsTransition(const std::optional<Decision>& d, Mode from, Mode to,
                                        const std::string& code) {
  if (!d) return ::testing::AssertionFailure() << "no decision";
  if (d->from != from || d->to != to || d->code != code) {
    return ::testing::AssertionFailure()
           << "decision " << ModeName(d->from) << "→" << ModeName(d->to) << " ("
           << d->code << ": " << d->reason << "), expected " << ModeName(from) << "→"
           << ModeName(to) << " (" << code << ")";
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult IsRefusal(const std::optional<Decision>& d, Mode mode) {
  if (!d) return ::testing::AssertionFailure() << "no decision";
  if (d->from != mode || d->to != mode || d->direct) {
    return ::testing::AssertionFailure()
           << "decision " << ModeName(d->from) << "→" << ModeName(d->to)
           << " direct=" << d->direct << " (" << d->code << ": " << d->reason
           << "), expected a refusal in " << ModeName(mode);
  }
  return ::testing::AssertionSuccess();
}

/// A machine that started in STANDBY and was armed at kT0 (its last directive is at kT0).
SupervisorMachine ArmedAt(std::int64_t t = kT0) {
  SupervisorMachine m(kReadmitNs, Mode::kStandby, "starting", false, t - 10 * kMs);
  const auto d = m.Tick(Healthy(), t);
  EXPECT_TRUE(IsTransition(d, Mode::kStandby, Mode::kActive, "armed_at_start"));
  return m;
}

/// Armed at kT0, then sent to SAFE at `t` by a non-latching alarm.
SupervisorMachine SafeAt(std::int64_t t, const std::string& code = "measurement_lost") {
  SupervisorMachine m = ArmedAt();
  EXPECT_TRUE(IsTransition(m.OnAlarm(code, "sensor: test", t), Mode::kActive, Mode::kSafe, code));
  EXPECT_FALSE(m.latched());
  return m;
}

/// Ticks with `h` every 10 ms over [from, to]; returns the first decision, if any.
std::optional<Decision> TickOver(SupervisorMachine& m, const Health& h, std::int64_t from,
                                 std::int64_t to) {
  for (std::int64_t t = from; t <= to; t += 10 * kMs) {
    if (auto d = m.Tick(h, t)) return d;
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
// SeverityOf

TEST(SeverityOf, LatchingCodes) {
  for (const char* code : {"divergence", "operator_safe"}) {
    EXPECT_EQ(SeverityOf(code), Severity::kLatch) << code;
  }
}

TEST(SeverityOf, SafeCodesIncludeExactMeasurementAndCommandFaults) {
  for (const char* code : {"measurement_lost", "measurement_stuck", "controller_lost",
                           "sensor_lost", "plant_lost", "actuator_safe", "plant_silent"}) {
    EXPECT_EQ(SeverityOf(code), Severity::kSafe) << code;
  }
}

TEST(SeverityOf, DegradeCodes) {
  for (const char* code :
       {"measurement_non_finite", "measurement_out_of_range", "measurement_spike",
        "measurement_gap", "command_gap", "command_timeout", "command_stale", "command_corrupt",
        "command_missing", "force_saturated", "wind_missing", "wind_lost",
        "primary_controller_lost"}) {
    EXPECT_EQ(SeverityOf(code), Severity::kDegrade) << code;
  }
}

TEST(SeverityOf, AnythingElseIsInfo) {
  for (const char* code :
       {"standby_takeover", "supervisor_recovered", "loop_finished", "", "xmeasurement_nan",
        "measurement_jump", "measurement_", "command_", "command_late", "command_crc",
        "measurement", "commands", "wind", "divergence_suspected", "plant_lost_briefly"}) {
    EXPECT_EQ(SeverityOf(code), Severity::kInfo) << "'" << code << "'";
  }
}

TEST(SeverityOf, SeveritiesAreOrderedByStrength) {
  EXPECT_LT(Severity::kInfo, Severity::kDegrade);
  EXPECT_LT(Severity::kDegrade, Severity::kSafe);
  EXPECT_LT(Severity::kSafe, Severity::kLatch);
}

// ---------------------------------------------------------------------------------------------
// Construction and STANDBY

TEST(SupervisorMachine, StartsInTheGivenModeWithItsReasonAndLatch) {
  SupervisorMachine m(kReadmitNs, Mode::kSafe, "taken up", true, kT0);
  EXPECT_EQ(m.mode(), Mode::kSafe);
  EXPECT_EQ(m.reason(), "taken up");
  EXPECT_TRUE(m.latched());
  EXPECT_TRUE(m.ActiveAlarms(kT0).empty());
}

TEST(SupervisorMachine, StandbyIgnoresAlarmsOfEverySeverity) {
  SupervisorMachine m(kReadmitNs, Mode::kStandby, "starting", false, kT0);
  std::int64_t t = kT0;
  for (const char* code :
       {"standby_takeover", "force_saturated", "measurement_non_finite", "command_timeout",
        "controller_lost", "divergence", "plant_silent", "operator_safe"}) {
    EXPECT_EQ(m.OnAlarm(code, "test", t += kMs), std::nullopt) << code;
    EXPECT_EQ(m.mode(), Mode::kStandby) << code;
    EXPECT_FALSE(m.latched()) << code;
  }
  EXPECT_EQ(m.reason(), "starting");
}

TEST(SupervisorMachine, ArmsAtStartWhenTheActuatorIsAlreadyActive) {
  SupervisorMachine m(kReadmitNs, Mode::kStandby, "starting", false, kT0);
  const auto d = m.Tick(Healthy(), kT0 + 10 * kMs);
  ASSERT_TRUE(IsTransition(d, Mode::kStandby, Mode::kActive, "armed_at_start"));
  EXPECT_FALSE(d->direct) << "the actuator is already ACTIVE: no directive to send";
  EXPECT_FALSE(d->latched);
  EXPECT_EQ(m.mode(), Mode::kActive);
  EXPECT_EQ(m.reason(), d->reason);
  EXPECT_FALSE(m.reason().empty());
}

TEST(SupervisorMachine, DoesNotArmAtStartUnlessTheLoopRunsAndEveryoneIsAlive) {
  SupervisorMachine m(kReadmitNs, Mode::kStandby, "starting", false, kT0);
  Health not_running = Healthy();
  not_running.plant_running = false;
  EXPECT_EQ(m.Tick(not_running, kT0 + 10 * kMs), std::nullopt);
  EXPECT_EQ(m.Tick(Lost({"sensor"}, true), kT0 + 20 * kMs), std::nullopt);
  EXPECT_EQ(m.Tick(Lost({"wind"}, true), kT0 + 30 * kMs), std::nullopt);
  EXPECT_EQ(m.Tick(Lost({"recorder"}, true), kT0 + 40 * kMs), std::nullopt)
      << "any lost service blocks arming";
  EXPECT_EQ(m.mode(), Mode::kStandby);
  EXPECT_TRUE(IsTransition(m.Tick(Healthy(), kT0 + 50 * kMs), Mode::kStandby, Mode::kActive,
                           "armed_at_start"));
}

TEST(SupervisorMachine, StaysInStandbyWhileTheActuatorIsNotActiveAndNobodyArms) {
  SupervisorMachine m(kReadmitNs, Mode::kStandby, "starting", false, kT0);
  for (const Mode actuator : {Mode::kStandby, Mode::kDegraded, Mode::kSafe}) {
    Health h = Healthy();
    h.actuator = actuator;
    EXPECT_EQ(TickOver(m, h, kT0, kT0 + 500 * kMs), std::nullopt) << ModeName(actuator);
    EXPECT_EQ(m.mode(), Mode::kStandby);
  }
}

TEST(SupervisorMachine, OperatorArmWaitsUntilEveryoneIsAliveAndTheLoopRuns) {
  SupervisorMachine m(kReadmitNs, Mode::kStandby, "starting", false, kT0);
  Health h = Healthy();
  h.actuator = Mode::kStandby;
  h.plant_running = false;
  EXPECT_EQ(m.OnOperator("arm", kT0), std::nullopt) << "armed by a later Tick, not at once";
  EXPECT_EQ(m.mode(), Mode::kStandby);
  EXPECT_EQ(m.Tick(h, kT0 + 10 * kMs), std::nullopt) << "loop not running";
  h.plant_running = true;
  h.lost = {"controller"};
  EXPECT_EQ(m.Tick(h, kT0 + 20 * kMs), std::nullopt) << "controller lost";
  h.lost = {"sensor", "wind"};
  EXPECT_EQ(m.Tick(h, kT0 + 30 * kMs), std::nullopt) << "sensor and wind lost";
  EXPECT_EQ(m.mode(), Mode::kStandby);
  h.lost.clear();
  const auto d = m.Tick(h, kT0 + 40 * kMs);
  ASSERT_TRUE(IsTransition(d, Mode::kStandby, Mode::kActive, "operator_arm"));
  EXPECT_TRUE(d->direct) << "the actuator is in STANDBY and must be told";
  EXPECT_FALSE(d->latched);
  EXPECT_EQ(m.mode(), Mode::kActive);
}

TEST(SupervisorMachine, OperatorArmTakesPrecedenceOverArmedAtStart) {
  SupervisorMachine m(kReadmitNs, Mode::kStandby, "starting", false, kT0);
  EXPECT_EQ(m.OnOperator("arm", kT0), std::nullopt);
  const auto d = m.Tick(Healthy(), kT0 + 10 * kMs);
  ASSERT_TRUE(IsTransition(d, Mode::kStandby, Mode::kActive, "operator_arm"));
  EXPECT_TRUE(d->direct);
}

TEST(SupervisorMachine, ArmWhenAlreadyArmedIsRefused) {
  SupervisorMachine m = ArmedAt();
  const auto d = m.OnOperator("arm", kT0 + 10 * kMs);
  ASSERT_TRUE(IsRefusal(d, Mode::kActive));
  EXPECT_EQ(d->code, "operator_arm");
  EXPECT_TRUE(Has(d->reason, "already armed")) << d->reason;
  EXPECT_TRUE(Has(d->reason, "ACTIVE")) << d->reason;
  EXPECT_EQ(m.mode(), Mode::kActive);
}

TEST(SupervisorMachine, UnknownOperatorRequestIsRefusedByName) {
  SupervisorMachine m = ArmedAt();
  const auto d = m.OnOperator("dance", kT0 + 10 * kMs);
  ASSERT_TRUE(IsRefusal(d, Mode::kActive));
  EXPECT_TRUE(Has(d->reason, "'dance'")) << d->reason;
  EXPECT_EQ(m.mode(), Mode::kActive);
}

// ---------------------------------------------------------------------------------------------
// ACTIVE ⇄ DEGRADED

TEST(SupervisorMachine, DegradeAlarmTakesActiveToDegradedWithADirective) {
  SupervisorMachine m = ArmedAt();
  const auto d = m.OnAlarm("force_saturated", "controller: at the limit", kT0 + 50 * kMs);
  ASSERT_TRUE(IsTransition(d, Mode::kActive, Mode::kDegraded, "force_saturated"));
  EXPECT_TRUE(d->direct);
  EXPECT_FALSE(d->latched);
  EXPECT_EQ(d->reason, "controller: at the limit");
  EXPECT_EQ(m.mode(), Mode::kDegraded);
  EXPECT_EQ(m.reason(), "controller: at the limit");
}

TEST(SupervisorMachine, EveryDegradeCodeDegrades) {
  for (const char* code : {"measurement_non_finite", "command_stale", "force_saturated", "wind_missing",
                           "wind_lost", "primary_controller_lost"}) {
    SupervisorMachine m = ArmedAt();
    EXPECT_TRUE(
        IsTransition(m.OnAlarm(code, "x", kT0 + kMs), Mode::kActive, Mode::kDegraded, code));
  }
}

TEST(SupervisorMachine, InfoAlarmChangesNothing) {
  SupervisorMachine m = ArmedAt();
  EXPECT_EQ(m.OnAlarm("standby_takeover", "controller-standby: took over", kT0 + kMs),
            std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kActive);
  EXPECT_EQ(m.Tick(Healthy(), kT0 + kMs), std::nullopt) << "an info code raised now is no cause";
  EXPECT_EQ(m.mode(), Mode::kActive);
  EXPECT_TRUE(m.ActiveAlarms(kT0 + kMs).empty());
}

TEST(SupervisorMachine, DegradeAlarmWhileDegradedDecidesNothingNew) {
  SupervisorMachine m = ArmedAt();
  ASSERT_TRUE(m.OnAlarm("force_saturated", "x", kT0 + kMs));
  EXPECT_EQ(m.OnAlarm("measurement_non_finite", "y", kT0 + 2 * kMs), std::nullopt);
  EXPECT_EQ(m.OnAlarm("force_saturated", "x", kT0 + 3 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kDegraded);
  EXPECT_EQ(m.reason(), "x");
}

TEST(SupervisorMachine, DegradedRecoversAfterReadmitWithoutAlarmsNotBefore) {
  SupervisorMachine m = ArmedAt();
  const std::int64_t t1 = kT0 + 50 * kMs;
  ASSERT_TRUE(m.OnAlarm("force_saturated", "x", t1));
  EXPECT_EQ(TickOver(m, Healthy(), t1, t1 + 190 * kMs), std::nullopt);
  EXPECT_EQ(m.Tick(Healthy(), t1 + 199 * kMs), std::nullopt);
  EXPECT_EQ(m.Tick(Healthy(), t1 + kReadmitNs - 1), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kDegraded);
  const auto d = m.Tick(Healthy(), t1 + kReadmitNs);
  ASSERT_TRUE(IsTransition(d, Mode::kDegraded, Mode::kActive, "recovered"));
  EXPECT_TRUE(d->direct);
  EXPECT_FALSE(d->latched);
  EXPECT_EQ(m.mode(), Mode::kActive);
}

TEST(SupervisorMachine, RepeatedAlarmPostponesRecoveryFromDegraded) {
  SupervisorMachine m = ArmedAt();
  const std::int64_t t1 = kT0 + 50 * kMs;
  ASSERT_TRUE(m.OnAlarm("force_saturated", "x", t1));
  EXPECT_EQ(m.OnAlarm("force_saturated", "x", t1 + 150 * kMs), std::nullopt);
  EXPECT_EQ(m.Tick(Healthy(), t1 + 200 * kMs), std::nullopt);
  EXPECT_EQ(m.Tick(Healthy(), t1 + 349 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kDegraded);
  EXPECT_TRUE(
      IsTransition(m.Tick(Healthy(), t1 + 350 * kMs), Mode::kDegraded, Mode::kActive, "recovered"));
}

TEST(SupervisorMachine, AnotherDegradeCodePostponesRecoveryToo) {
  SupervisorMachine m = ArmedAt();
  const std::int64_t t1 = kT0 + 50 * kMs;
  ASSERT_TRUE(m.OnAlarm("force_saturated", "x", t1));
  EXPECT_EQ(m.OnAlarm("measurement_non_finite", "y", t1 + 100 * kMs), std::nullopt);
  EXPECT_EQ(m.Tick(Healthy(), t1 + 299 * kMs), std::nullopt);
  EXPECT_TRUE(
      IsTransition(m.Tick(Healthy(), t1 + 300 * kMs), Mode::kDegraded, Mode::kActive, "recovered"));
}

TEST(SupervisorMachine, InfoAlarmDoesNotPostponeRecoveryFromDegraded) {
  SupervisorMachine m = ArmedAt();
  const std::int64_t t1 = kT0 + 50 * kMs;
  ASSERT_TRUE(m.OnAlarm("force_saturated", "x", t1));
  EXPECT_EQ(m.OnAlarm("standby_takeover", "y", t1 + 150 * kMs), std::nullopt);
  EXPECT_TRUE(IsTransition(m.Tick(Healthy(), t1 + kReadmitNs), Mode::kDegraded, Mode::kActive,
                           "recovered"));
}

// ---------------------------------------------------------------------------------------------
// → SAFE and back

TEST(SupervisorMachine, SafeAlarmTakesActiveToSafe) {
  SupervisorMachine m = ArmedAt();
  const auto d = m.OnAlarm("measurement_lost", "plant: no command", kT0 + 50 * kMs);
  ASSERT_TRUE(IsTransition(d, Mode::kActive, Mode::kSafe, "measurement_lost"));
  EXPECT_TRUE(d->direct);
  EXPECT_FALSE(d->latched);
  EXPECT_EQ(d->reason, "plant: no command");
  EXPECT_EQ(m.mode(), Mode::kSafe);
  EXPECT_FALSE(m.latched());
}

TEST(SupervisorMachine, SafeAlarmTakesDegradedToSafe) {
  SupervisorMachine m = ArmedAt();
  ASSERT_TRUE(m.OnAlarm("force_saturated", "x", kT0 + kMs));
  const auto d = m.OnAlarm("measurement_stuck", "sensor: stuck", kT0 + 2 * kMs);
  ASSERT_TRUE(IsTransition(d, Mode::kDegraded, Mode::kSafe, "measurement_stuck"));
  EXPECT_TRUE(d->direct);
  EXPECT_FALSE(d->latched);
}

TEST(SupervisorMachine, EverySafeCodeGoesSafeUnlatched) {
  for (const char* code : {"measurement_lost", "measurement_stuck",
                           "controller_lost", "sensor_lost", "plant_lost", "actuator_safe"}) {
    SupervisorMachine m = ArmedAt();
    EXPECT_TRUE(IsTransition(m.OnAlarm(code, "x", kT0 + kMs), Mode::kActive, Mode::kSafe, code));
    EXPECT_FALSE(m.latched()) << code;
  }
}

TEST(SupervisorMachine, AlarmsWhileSafeDecideNothingNew) {
  SupervisorMachine m = SafeAt(kT0 + kMs);
  EXPECT_EQ(m.OnAlarm("measurement_lost", "x", kT0 + 2 * kMs), std::nullopt);
  EXPECT_EQ(m.OnAlarm("force_saturated", "x", kT0 + 3 * kMs), std::nullopt);
  EXPECT_EQ(m.OnAlarm("standby_takeover", "x", kT0 + 4 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kSafe);
}

TEST(SupervisorMachine, SafeRecoversAfterReadmitCleanNotBefore) {
  const std::int64_t t1 = kT0 + 50 * kMs;
  SupervisorMachine m = SafeAt(t1);
  EXPECT_EQ(TickOver(m, Healthy(), t1, t1 + 190 * kMs), std::nullopt);
  EXPECT_EQ(m.Tick(Healthy(), t1 + 199 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kSafe);
  const auto d = m.Tick(Healthy(), t1 + kReadmitNs);
  ASSERT_TRUE(IsTransition(d, Mode::kSafe, Mode::kActive, "recovered"));
  EXPECT_TRUE(d->direct);
  EXPECT_FALSE(d->latched);
  EXPECT_EQ(m.mode(), Mode::kActive);
}

TEST(SupervisorMachine, AnyNonInfoAlarmWhileSafePostponesRecovery) {
  const std::int64_t t1 = kT0 + 50 * kMs;
  for (const char* code : {"command_timeout", "force_saturated"}) {
    SupervisorMachine m = SafeAt(t1);
    EXPECT_EQ(m.OnAlarm(code, "x", t1 + 100 * kMs), std::nullopt);
    EXPECT_EQ(m.Tick(Healthy(), t1 + 299 * kMs), std::nullopt) << code;
    EXPECT_TRUE(
        IsTransition(m.Tick(Healthy(), t1 + 300 * kMs), Mode::kSafe, Mode::kActive, "recovered"))
        << code;
  }
}

TEST(SupervisorMachine, SafeRecoversOnlyWithAControllerAlive) {
  const std::int64_t t1 = kT0 + 50 * kMs;
  SupervisorMachine m = SafeAt(t1);
  Health h = Healthy();
  h.any_controller_alive = false;
  EXPECT_EQ(TickOver(m, h, t1 + 200 * kMs, t1 + 1000 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kSafe);
  EXPECT_TRUE(
      IsTransition(m.Tick(Healthy(), t1 + 1010 * kMs), Mode::kSafe, Mode::kActive, "recovered"));
}

TEST(SupervisorMachine, SafeRecoversOnlyWhileThePlantRuns) {
  const std::int64_t t1 = kT0 + 50 * kMs;
  SupervisorMachine m = SafeAt(t1);
  Health h = Healthy();
  h.plant_running = false;
  EXPECT_EQ(TickOver(m, h, t1 + 200 * kMs, t1 + 1000 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kSafe);
  EXPECT_TRUE(
      IsTransition(m.Tick(Healthy(), t1 + 1010 * kMs), Mode::kSafe, Mode::kActive, "recovered"));
}

TEST(SupervisorMachine, SafeRecoversOnlyWhileThePlantStreamIsOk) {
  const std::int64_t t1 = kT0 + 50 * kMs;
  SupervisorMachine m = SafeAt(t1);
  // A stream that is not ok from a plant that is not running raises nothing (and latches nothing)
  // but still holds SAFE.
  Health h = Healthy();
  h.plant_running = false;
  h.plant_stream_ok = false;
  EXPECT_EQ(TickOver(m, h, t1 + 200 * kMs, t1 + 1000 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kSafe);
  EXPECT_FALSE(m.latched());
  EXPECT_TRUE(
      IsTransition(m.Tick(Healthy(), t1 + 1010 * kMs), Mode::kSafe, Mode::kActive, "recovered"));
}

TEST(SupervisorMachine, SilentRunningPlantWhileSafeHoldsSafeUntilItStreamsAgain) {
  const std::int64_t t1 = kT0 + 50 * kMs;
  SupervisorMachine m = SafeAt(t1);
  Health h = Healthy();
  h.plant_stream_ok = false;
  EXPECT_EQ(TickOver(m, h, t1 + 10 * kMs, t1 + 1000 * kMs), std::nullopt);
  EXPECT_FALSE(m.latched());
  EXPECT_EQ(m.mode(), Mode::kSafe);
  EXPECT_EQ(TickOver(m, Healthy(), t1 + 1010 * kMs, t1 + 1190 * kMs), std::nullopt)
      << "not before the readmission interval";
  const auto d = TickOver(m, Healthy(), t1 + 1200 * kMs, t1 + 1300 * kMs);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->to, Mode::kActive);
}

// ---------------------------------------------------------------------------------------------
// Latched SAFE

TEST(SupervisorMachine, DivergenceLatchesSafeAndNeverAutoRecovers) {
  SupervisorMachine m = ArmedAt();
  const std::int64_t t1 = kT0 + 50 * kMs;
  const auto d = m.OnAlarm("divergence", "controller: diverging", t1);
  ASSERT_TRUE(IsTransition(d, Mode::kActive, Mode::kSafe, "divergence"));
  EXPECT_TRUE(d->direct);
  EXPECT_TRUE(d->latched);
  EXPECT_TRUE(m.latched());
  EXPECT_EQ(TickOver(m, Healthy(), t1, t1 + 10'000 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kSafe);
}

TEST(SupervisorMachine, DivergenceFromDegradedLatchesToo) {
  SupervisorMachine m = ArmedAt();
  ASSERT_TRUE(m.OnAlarm("force_saturated", "x", kT0 + kMs));
  const auto d = m.OnAlarm("divergence", "y", kT0 + 2 * kMs);
  ASSERT_TRUE(IsTransition(d, Mode::kDegraded, Mode::kSafe, "divergence"));
  EXPECT_TRUE(d->latched);
}

TEST(SupervisorMachine, LatchingAlarmWhileSafeLatchesIt) {
  const std::int64_t t1 = kT0 + 50 * kMs;
  SupervisorMachine m = SafeAt(t1, "measurement_lost");
  EXPECT_EQ(m.OnAlarm("divergence", "x", t1 + 10 * kMs), std::nullopt);
  EXPECT_TRUE(m.latched());
  EXPECT_EQ(TickOver(m, Healthy(), t1 + 20 * kMs, t1 + 5000 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kSafe);
}

TEST(SupervisorMachine, OperatorSafeLatchesAndNeverAutoRecovers) {
  SupervisorMachine m = ArmedAt();
  const std::int64_t t1 = kT0 + 50 * kMs;
  const auto d = m.OnOperator("safe", t1);
  ASSERT_TRUE(IsTransition(d, Mode::kActive, Mode::kSafe, "operator_safe"));
  EXPECT_TRUE(d->direct);
  EXPECT_TRUE(d->latched);
  EXPECT_TRUE(m.latched());
  EXPECT_EQ(TickOver(m, Healthy(), t1, t1 + 10'000 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kSafe);
}

TEST(SupervisorMachine, OperatorSafeFromStandbyLatches) {
  SupervisorMachine m(kReadmitNs, Mode::kStandby, "starting", false, kT0);
  const auto d = m.OnOperator("safe", kT0 + kMs);
  ASSERT_TRUE(IsTransition(d, Mode::kStandby, Mode::kSafe, "operator_safe"));
  EXPECT_TRUE(d->latched);
  EXPECT_TRUE(m.latched());
  EXPECT_EQ(TickOver(m, Healthy(), kT0 + 10 * kMs, kT0 + 5000 * kMs), std::nullopt);
}

TEST(SupervisorMachine, OperatorSafeWhileSafeLatchesWithARefusal) {
  const std::int64_t t1 = kT0 + 50 * kMs;
  SupervisorMachine m = SafeAt(t1, "measurement_lost");
  const auto d = m.OnOperator("safe", t1 + 10 * kMs);
  ASSERT_TRUE(IsRefusal(d, Mode::kSafe));
  EXPECT_EQ(d->code, "operator_safe");
  EXPECT_TRUE(d->latched);
  EXPECT_TRUE(Has(d->reason, "latched")) << d->reason;
  EXPECT_TRUE(m.latched());
  EXPECT_EQ(TickOver(m, Healthy(), t1 + 20 * kMs, t1 + 5000 * kMs), std::nullopt)
      << "the latch holds where the command_timeout alone would have recovered";
}

TEST(SupervisorMachine, SilentRunningPlantGoesSafeAndRecoversWhenItStreamsAgain) {
  SupervisorMachine m = ArmedAt();
  const std::int64_t t1 = kT0 + 50 * kMs;
  Health h = Healthy();
  h.plant_stream_ok = false;
  const auto d = m.Tick(h, t1);
  ASSERT_TRUE(IsTransition(d, Mode::kActive, Mode::kSafe, "plant_silent"));
  EXPECT_TRUE(d->direct);
  EXPECT_FALSE(m.latched()) << "a stall of the host is no reason to latch";
  EXPECT_TRUE(Has(m.reason(), "plant")) << m.reason();
  EXPECT_EQ(Sorted(m.ActiveAlarms(t1)), Sorted(Codes{"plant_silent"}));
  // Silent on: SAFE holds, the alarm repeats with every tick.
  EXPECT_EQ(TickOver(m, h, t1 + 10 * kMs, t1 + 1000 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kSafe);
  // Streaming again: back to ACTIVE after the readmission interval.
  const auto back = TickOver(m, Healthy(), t1 + 1010 * kMs, t1 + 1500 * kMs);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->to, Mode::kActive);
}

TEST(SupervisorMachine, SilentRunningPlantGoesSafeFromDegraded) {
  SupervisorMachine m = ArmedAt();
  ASSERT_TRUE(m.OnAlarm("force_saturated", "x", kT0 + kMs));
  Health h = Healthy();
  h.plant_stream_ok = false;
  const auto d = m.Tick(h, kT0 + 10 * kMs);
  ASSERT_TRUE(IsTransition(d, Mode::kDegraded, Mode::kSafe, "plant_silent"));
}

TEST(SupervisorMachine, SilenceFromAPlantThatIsNotRunningIsNoAlarm) {
  SupervisorMachine m = ArmedAt();
  Health h = Healthy();
  h.plant_running = false;
  h.plant_stream_ok = false;
  EXPECT_EQ(TickOver(m, h, kT0 + 10 * kMs, kT0 + 500 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kActive);
  EXPECT_TRUE(m.ActiveAlarms(kT0 + 500 * kMs).empty());
}

TEST(SupervisorMachine, ConstructedLatchedSafeNeverAutoRecovers) {
  SupervisorMachine m(kReadmitNs, Mode::kSafe, "taken up", true, kT0);
  EXPECT_EQ(TickOver(m, Healthy(), kT0, kT0 + 5000 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kSafe);
}

// ---------------------------------------------------------------------------------------------
// Operator resume

TEST(SupervisorMachine, ResumeIsRefusedWhileAnAlarmIsActive) {
  SupervisorMachine m = ArmedAt();
  const std::int64_t t1 = kT0 + 50 * kMs;
  ASSERT_TRUE(m.OnAlarm("divergence", "x", t1));
  const auto d = m.OnOperator("resume", t1 + 100 * kMs);
  ASSERT_TRUE(IsRefusal(d, Mode::kSafe));
  EXPECT_EQ(d->code, "operator_resume");
  EXPECT_TRUE(Has(d->reason, "divergence")) << d->reason;
  EXPECT_TRUE(d->latched);
  EXPECT_TRUE(m.latched()) << "a refused resume keeps the latch";
  EXPECT_EQ(m.mode(), Mode::kSafe);
  EXPECT_EQ(m.OnOperator("resume", t1 + kReadmitNs - 1)->to, Mode::kSafe);
  EXPECT_EQ(TickOver(m, Healthy(), t1 + 210 * kMs, t1 + 2000 * kMs), std::nullopt);
}

TEST(SupervisorMachine, ResumeIsAcceptedWhenCleanAndClearsTheLatch) {
  SupervisorMachine m = ArmedAt();
  const std::int64_t t1 = kT0 + 50 * kMs;
  ASSERT_TRUE(m.OnAlarm("divergence", "x", t1));
  const auto d = m.OnOperator("resume", t1 + kReadmitNs);
  ASSERT_TRUE(IsTransition(d, Mode::kSafe, Mode::kActive, "operator_resume"));
  EXPECT_TRUE(d->direct);
  EXPECT_FALSE(d->latched);
  EXPECT_FALSE(m.latched());
  EXPECT_EQ(m.mode(), Mode::kActive);
}

TEST(SupervisorMachine, ResumeRightAfterOperatorSafeIsAccepted) {
  SupervisorMachine m = ArmedAt();
  ASSERT_TRUE(m.OnOperator("safe", kT0 + 50 * kMs));
  const auto d = m.OnOperator("resume", kT0 + 60 * kMs);
  ASSERT_TRUE(IsTransition(d, Mode::kSafe, Mode::kActive, "operator_resume"))
      << "the operator's own SAFE is no alarm against their resume";
  EXPECT_FALSE(m.latched());
}

TEST(SupervisorMachine, ResumeAfterOperatorSafeStillNamesAnotherActiveAlarm) {
  SupervisorMachine m = ArmedAt();
  ASSERT_TRUE(m.OnAlarm("measurement_lost", "x", kT0 + 50 * kMs));
  ASSERT_TRUE(m.OnOperator("safe", kT0 + 60 * kMs));
  const auto d = m.OnOperator("resume", kT0 + 70 * kMs);
  ASSERT_TRUE(IsRefusal(d, Mode::kSafe));
  EXPECT_TRUE(Has(d->reason, "measurement_lost")) << d->reason;
  EXPECT_FALSE(Has(d->reason, "operator_safe")) << d->reason;
}

TEST(SupervisorMachine, ResumeIgnoresInfoAlarms) {
  SupervisorMachine m = ArmedAt();
  ASSERT_TRUE(m.OnOperator("safe", kT0 + 50 * kMs));
  EXPECT_EQ(m.OnAlarm("standby_takeover", "x", kT0 + 55 * kMs), std::nullopt);
  EXPECT_TRUE(IsTransition(m.OnOperator("resume", kT0 + 60 * kMs), Mode::kSafe, Mode::kActive,
                           "operator_resume"));
}

TEST(SupervisorMachine, ResumeFromDegradedIsRefusedWhileItsAlarmIsActive) {
  SupervisorMachine m = ArmedAt();
  ASSERT_TRUE(m.OnAlarm("force_saturated", "x", kT0 + 50 * kMs));
  const auto d = m.OnOperator("resume", kT0 + 60 * kMs);
  ASSERT_TRUE(IsRefusal(d, Mode::kDegraded));
  EXPECT_TRUE(Has(d->reason, "force_saturated")) << d->reason;
}

TEST(SupervisorMachine, ResumeWithNothingToResumeFromIsRefused) {
  SupervisorMachine standby(kReadmitNs, Mode::kStandby, "starting", false, kT0);
  const auto s = standby.OnOperator("resume", kT0);
  ASSERT_TRUE(IsRefusal(s, Mode::kStandby));
  EXPECT_TRUE(Has(s->reason, "STANDBY")) << s->reason;

  SupervisorMachine active = ArmedAt();
  const auto a = active.OnOperator("resume", kT0 + kMs);
  ASSERT_TRUE(IsRefusal(a, Mode::kActive));
  EXPECT_TRUE(Has(a->reason, "nothing to resume")) << a->reason;
}

// ---------------------------------------------------------------------------------------------
// Lost services (Tick)

TEST(SupervisorMachine, LostControllerWithStandbyAliveDegrades) {
  SupervisorMachine m = ArmedAt();
  const std::int64_t t1 = kT0 + 50 * kMs;
  const auto d = m.Tick(Lost({"controller"}, true), t1);
  ASSERT_TRUE(IsTransition(d, Mode::kActive, Mode::kDegraded, "primary_controller_lost"));
  EXPECT_TRUE(d->direct);
  EXPECT_FALSE(d->latched);
  EXPECT_TRUE(Has(d->reason, "controller")) << d->reason;
  // Still lost: stays DEGRADED; back to ACTIVE readmit after the primary returns.
  EXPECT_EQ(TickOver(m, Lost({"controller"}, true), t1 + 10 * kMs, t1 + 1000 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kDegraded);
  EXPECT_EQ(TickOver(m, Healthy(), t1 + 1010 * kMs, t1 + 1000 * kMs + kReadmitNs - kMs),
            std::nullopt);
  EXPECT_TRUE(IsTransition(m.Tick(Healthy(), t1 + 1000 * kMs + kReadmitNs), Mode::kDegraded,
                           Mode::kActive, "recovered"));
}

TEST(SupervisorMachine, LostControllerWithoutStandbyGoesSafe) {
  SupervisorMachine m = ArmedAt();
  const std::int64_t t1 = kT0 + 50 * kMs;
  const auto d = m.Tick(Lost({"controller"}, false), t1);
  ASSERT_TRUE(IsTransition(d, Mode::kActive, Mode::kSafe, "controller_lost"));
  EXPECT_TRUE(d->direct);
  EXPECT_FALSE(d->latched);
  EXPECT_TRUE(Has(d->reason, "controller")) << d->reason;
  EXPECT_EQ(Sorted(m.ActiveAlarms(t1)), Sorted(Codes{"controller_lost"}));
}

TEST(SupervisorMachine, LostControllerWhileDegradedWithoutStandbyGoesSafe) {
  SupervisorMachine m = ArmedAt();
  ASSERT_TRUE(m.Tick(Lost({"controller"}, true), kT0 + 10 * kMs));
  ASSERT_EQ(m.mode(), Mode::kDegraded);
  EXPECT_TRUE(IsTransition(m.Tick(Lost({"controller"}, false), kT0 + 20 * kMs), Mode::kDegraded,
                           Mode::kSafe, "controller_lost"));
}

TEST(SupervisorMachine, LostSensorOrPlantGoesSafeAndLostWindDegrades) {
  struct Case {
    const char* service;
    Mode to;
    const char* code;
  };
  for (const Case& c :
       {Case{"sensor", Mode::kSafe, "sensor_lost"}, Case{"plant", Mode::kSafe, "plant_lost"},
        Case{"wind", Mode::kDegraded, "wind_lost"}}) {
    SupervisorMachine m = ArmedAt();
    const auto d = m.Tick(Lost({c.service}, true), kT0 + 10 * kMs);
    ASSERT_TRUE(IsTransition(d, Mode::kActive, c.to, c.code)) << c.service;
    EXPECT_TRUE(Has(d->reason, c.service)) << d->reason;
    EXPECT_FALSE(d->latched);
  }
}

TEST(SupervisorMachine, LostSafetyCriticalServiceWinsOverADegradingOneInTheSameTick) {
  // Whatever the order of names, a SAFE-severity loss decides over a DEGRADE-severity one.
  for (const std::vector<std::string>& lost : {std::vector<std::string>{"controller", "sensor"},
                                               std::vector<std::string>{"sensor", "controller"},
                                               std::vector<std::string>{"wind", "plant"}}) {
    SupervisorMachine m = ArmedAt();
    const auto d = m.Tick(Lost(lost, true), kT0 + 10 * kMs);
    ASSERT_TRUE(d) << lost[0] << "+" << lost[1];
    EXPECT_EQ(d->to, Mode::kSafe) << lost[0] << "+" << lost[1] << " → " << d->code;
    EXPECT_TRUE(d->code == "sensor_lost" || d->code == "plant_lost") << d->code;
    EXPECT_TRUE(Has(d->reason, lost[0])) << d->reason;
    EXPECT_TRUE(Has(d->reason, lost[1])) << d->reason;
  }
}

TEST(SupervisorMachine, LostUntrackedServiceRaisesNothingOnceArmed) {
  SupervisorMachine m = ArmedAt();
  EXPECT_EQ(TickOver(m, Lost({"recorder"}, true), kT0 + 10 * kMs, kT0 + 500 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kActive);
  EXPECT_TRUE(m.ActiveAlarms(kT0 + 500 * kMs).empty());
}

TEST(SupervisorMachine, StillLostServiceHoldsSafe) {
  SupervisorMachine m = ArmedAt();
  ASSERT_TRUE(m.Tick(Lost({"sensor"}, true), kT0 + 10 * kMs));
  EXPECT_EQ(TickOver(m, Lost({"sensor"}, true), kT0 + 20 * kMs, kT0 + 2000 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kSafe);
  EXPECT_EQ(TickOver(m, Healthy(), kT0 + 2010 * kMs, kT0 + 2000 * kMs + kReadmitNs - kMs),
            std::nullopt);
  EXPECT_TRUE(IsTransition(m.Tick(Healthy(), kT0 + 2000 * kMs + kReadmitNs), Mode::kSafe,
                           Mode::kActive, "recovered"));
}

// ---------------------------------------------------------------------------------------------
// The actuator going SAFE by itself

constexpr std::int64_t kReleaseNs = 300 * kMs;  // the default

TEST(SupervisorMachine, ActuatorSafeByItselfIsDegradedWhileItReleasesThenSafe) {
  SupervisorMachine m = ArmedAt();  // last directive at kT0
  Health h = Healthy();
  h.actuator = Mode::kSafe;
  EXPECT_EQ(m.Tick(h, kT0 + 50 * kMs), std::nullopt);  // within the directive grace
  EXPECT_EQ(m.Tick(h, kT0 + 99 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kActive);
  const std::int64_t t1 = kT0 + 101 * kMs;
  const auto d = m.Tick(h, t1);
  ASSERT_TRUE(IsTransition(d, Mode::kActive, Mode::kDegraded, "actuator_releasing"));
  EXPECT_FALSE(d->direct);  // the actuator's own release goes on: it may still ride through
  EXPECT_EQ(m.Tick(h, t1 + kReleaseNs - 1), std::nullopt);
  const auto s = m.Tick(h, t1 + kReleaseNs);
  ASSERT_TRUE(IsTransition(s, Mode::kDegraded, Mode::kSafe, "actuator_safe"));
  EXPECT_TRUE(s->direct);
  EXPECT_FALSE(s->latched);
  EXPECT_EQ(Sorted(m.ActiveAlarms(t1 + kReleaseNs)), Sorted(Codes{"actuator_safe"}));
}

TEST(SupervisorMachine, ARideThroughIsRecordedAsDegradedNeverSafe) {
  SupervisorMachine m = ArmedAt();
  Health h = Healthy();
  h.actuator = Mode::kSafe;
  const std::int64_t t1 = kT0 + 200 * kMs;
  ASSERT_TRUE(IsTransition(m.Tick(h, t1), Mode::kActive, Mode::kDegraded, "actuator_releasing"));
  // The commands came back 300 ms into the release: the actuator is ACTIVE again.
  EXPECT_EQ(TickOver(m, h, t1 + 10 * kMs, t1 + 290 * kMs), std::nullopt);
  h.actuator = Mode::kActive;
  const auto d = TickOver(m, h, t1 + 300 * kMs, t1 + 2000 * kMs);
  ASSERT_TRUE(IsTransition(d, Mode::kDegraded, Mode::kActive, "recovered"));
  // A later trip starts a new release count.
  h.actuator = Mode::kSafe;
  const std::int64_t t2 = t1 + 3000 * kMs;
  ASSERT_TRUE(IsTransition(m.Tick(h, t2), Mode::kActive, Mode::kDegraded, "actuator_releasing"));
  EXPECT_EQ(m.Tick(h, t2 + kReleaseNs - 1), std::nullopt);
}

TEST(SupervisorMachine, DirectiveGraceRunsFromTheLastDirective) {
  SupervisorMachine m = ArmedAt();
  const std::int64_t t1 = kT0 + 5000 * kMs;
  ASSERT_TRUE(m.OnAlarm("force_saturated", "x", t1));  // directive DEGRADED at t1
  Health h = Healthy();
  h.actuator = Mode::kSafe;
  EXPECT_EQ(m.Tick(h, t1 + 50 * kMs), std::nullopt);
  EXPECT_EQ(m.Tick(h, t1 + 99 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kDegraded);
  EXPECT_EQ(m.Tick(h, t1 + 101 * kMs), std::nullopt);  // counting the release from here
  EXPECT_TRUE(IsTransition(m.Tick(h, t1 + 101 * kMs + kReleaseNs), Mode::kDegraded, Mode::kSafe,
                           "actuator_safe"));
}

TEST(SupervisorMachine, ActuatorSafeIsNotLatchingAndRecovers) {
  SupervisorMachine m = ArmedAt();
  Health h = Healthy();
  h.actuator = Mode::kSafe;
  const std::int64_t t1 = kT0 + 200 * kMs;
  ASSERT_TRUE(m.Tick(h, t1));
  ASSERT_TRUE(IsTransition(m.Tick(h, t1 + kReleaseNs), Mode::kDegraded, Mode::kSafe,
                           "actuator_safe"));
  const std::int64_t t2 = t1 + kReleaseNs;
  EXPECT_EQ(m.Tick(h, t2 + 199 * kMs), std::nullopt);
  EXPECT_TRUE(IsTransition(m.Tick(h, t2 + kReadmitNs), Mode::kSafe, Mode::kActive, "recovered"));
}

TEST(SupervisorMachine, GapAlarmsDegradeWithoutDirectingTheActuator) {
  for (const char* code : {"command_gap", "command_timeout", "measurement_gap"}) {
    SupervisorMachine m = ArmedAt();
    const auto d = m.OnAlarm(code, "x", kT0 + kMs);
    ASSERT_TRUE(IsTransition(d, Mode::kActive, Mode::kDegraded, code));
    EXPECT_FALSE(d->direct) << code;
  }
  SupervisorMachine m = ArmedAt();
  const auto d = m.OnAlarm("measurement_spike", "x", kT0 + kMs);
  ASSERT_TRUE(IsTransition(d, Mode::kActive, Mode::kDegraded, "measurement_spike"));
  EXPECT_TRUE(d->direct);
}

TEST(SupervisorMachine, ActuatorModeIsIgnoredInStandby) {
  SupervisorMachine m(kReadmitNs, Mode::kStandby, "starting", false, kT0);
  Health h = Healthy();
  h.actuator = Mode::kSafe;
  EXPECT_EQ(TickOver(m, h, kT0 + 10 * kMs, kT0 + 1000 * kMs), std::nullopt);
  EXPECT_EQ(m.mode(), Mode::kStandby);
}

// ---------------------------------------------------------------------------------------------
// ActiveAlarms

TEST(SupervisorMachine, ActiveAlarmsListsNonInfoCodesRaisedWithinReadmit) {
  SupervisorMachine m = ArmedAt();
  const std::int64_t t1 = kT0 + 50 * kMs;
  m.OnAlarm("force_saturated", "x", t1);
  m.OnAlarm("standby_takeover", "x", t1 + 10 * kMs);
  m.OnAlarm("command_timeout", "x", t1 + 100 * kMs);
  m.Tick(Lost({"wind"}, true), t1 + 150 * kMs);
  EXPECT_EQ(Sorted(m.ActiveAlarms(t1 + 150 * kMs)),
            Sorted(Codes{"force_saturated", "command_timeout", "wind_lost"}));
  EXPECT_EQ(Sorted(m.ActiveAlarms(t1 + kReadmitNs - 1)),
            Sorted(Codes{"force_saturated", "command_timeout", "wind_lost"}));
  EXPECT_EQ(Sorted(m.ActiveAlarms(t1 + kReadmitNs)), Sorted(Codes{"command_timeout", "wind_lost"}));
  EXPECT_EQ(Sorted(m.ActiveAlarms(t1 + 300 * kMs - 1)),
            Sorted(Codes{"command_timeout", "wind_lost"}));
  EXPECT_EQ(Sorted(m.ActiveAlarms(t1 + 300 * kMs)), Sorted(Codes{"wind_lost"}));
  EXPECT_TRUE(m.ActiveAlarms(t1 + 350 * kMs).empty());
}

TEST(SupervisorMachine, ActiveAlarmsListsACodeOnceAtItsLatestTime) {
  SupervisorMachine m = ArmedAt();
  const std::int64_t t1 = kT0 + 50 * kMs;
  m.OnAlarm("force_saturated", "x", t1);
  m.OnAlarm("force_saturated", "x", t1 + 150 * kMs);
  EXPECT_EQ(Sorted(m.ActiveAlarms(t1 + 300 * kMs)), Sorted(Codes{"force_saturated"}));
  EXPECT_TRUE(m.ActiveAlarms(t1 + 350 * kMs).empty());
}

TEST(SupervisorMachine, OperatorSafeIsListedUntilResumed) {
  SupervisorMachine m = ArmedAt();
  ASSERT_TRUE(m.OnOperator("safe", kT0 + 50 * kMs));
  EXPECT_EQ(Sorted(m.ActiveAlarms(kT0 + 60 * kMs)), Sorted(Codes{"operator_safe"}));
  ASSERT_TRUE(m.OnOperator("resume", kT0 + 70 * kMs));
  EXPECT_TRUE(m.ActiveAlarms(kT0 + 80 * kMs).empty());
}

TEST(SupervisorMachine, TakenUpInSafeWaitsAReadmissionIntervalBeforeRecovering) {
  SupervisorMachine m(200 * kMs, Mode::kSafe, "taken up", false, 0);
  Health h;
  h.plant_running = true;
  h.plant_stream_ok = true;
  h.actuator = Mode::kSafe;
  h.any_controller_alive = true;
  EXPECT_FALSE(m.Tick(h, 10 * kMs).has_value());
  EXPECT_FALSE(m.Tick(h, 199 * kMs).has_value());
  const auto d = m.Tick(h, 200 * kMs);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->to, Mode::kActive);
}

}  // namespace
}  // namespace amdtdc::safety
